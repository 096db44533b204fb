# Default Snakemake profile, picked up automatically from the repo root (`snakemake -j2` or plain
# `snakemake`). Command-line options override these.
cores: 2
rerun-incomplete: true
printshellcmds: true
keep-going: false
# What makes Snakemake rerun a job whose outputs exist. We want exactly:
#   (a) a second run to do nothing,
#   (b) an edit of one config value to rerun only the jobs that use it (and their dependents),
#   (c) `touch src/perchpipe/liftingline.py` (or a git checkout that leaves bytes alone) to
#       rerun nothing, while a real edit of a module reruns the stages that run it.
# Config slices and the perchpipe code hashes reach every rule as `params:` (see
# workflow/rules/common.smk), so `params` gives (b) and the code half of (c); `input` reruns a
# job whose set of input files changed; `software-env` reruns on a changed conda env (only with
# --use-conda). `mtime` is listed because Snakemake 9 compares input and output times anyway
# (refined by checksums: an input that is newer but byte-identical does not count), which
# propagates reruns downstream; perchpipe's sources are not rule inputs, so it cannot break (c).
# `code` is left OUT on purpose: for `script:` rules Snakemake 9 implements it as "the adapter
# script is newer than the outputs", i.e. by mtime, so a `touch` or checkout of
# workflow/scripts/*.py would rerun the stage; the adapters' content is in the code hash instead.
rerun-triggers: [mtime, params, input, software-env]
# The `mtime` trigger is refined by checksums: an input newer than an output but byte-identical to
# the one the job last read does not rerun it. Snakemake records and compares those checksums only
# for files below max-checksum-file-size, 1 MB by default. The default study's largest artifact,
# the wing-body table, is 0.45 MB, but the table grows with the product of its grid axes: twice
# as fine in alpha and incidence passes 1 MB, and then a rebuilt but identical table (after a lost
# file or a kill) would rerun trim, stability, simulation and all 27 trajectory jobs. 64 MB leaves
# that room for any grid the schema allows that a laptop computes; hashing costs milliseconds.
# docs/howto.md, "When something goes wrong", explains recovery.
max-checksum-file-size: 64MB
