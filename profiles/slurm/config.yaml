# Slurm profile: every job is submitted with sbatch by snakemake-executor-plugin-slurm (a
# dependency of perchpipe, pinned in requirements.lock). Run from the repo root on the login node:
#
#   snakemake --profile profiles/slurm            (add -n for the plan)
#
# Snakemake then still loads profiles/default as the workflow profile, which wins key by key; the
# keys it shares with this file have the same values here (rerun-triggers above all), and its
# `cores: 2` does not cap a cluster run (with `jobs` set, Snakemake does not limit cores). To
# use this file alone: `snakemake --workflow-profile profiles/slurm`.
#
# Partition and account come from the environment, so nothing here needs editing per cluster:
#   PERCHPIPE_SLURM_PARTITION=long PERCHPIPE_SLURM_ACCOUNT=proj42 snakemake --profile profiles/slurm
# Unset, the cluster's default partition is used and no account is passed. Any key can also be
# overridden on the command line (e.g. `--jobs 20`, `--set-resources trajectory:runtime=240`).

executor: slurm
# Jobs queued or running at once. The workflow has 81 jobs on the default config, most of them
# short; 50 keeps the queue busy without flooding the scheduler.
jobs: 50
# (No `cores:`: `jobs` is the limit of a cluster run; every rule here is single-threaded.)
# Outputs are written on a compute node and read on the login node through the shared file
# system: wait this long for a file to appear before calling the job failed.
latency-wait: 60
rerun-incomplete: true
printshellcmds: true
keep-going: false
# One resubmission of a failed job (a node failure or a run over its time limit); the heavy rules
# below ask for more time on the second attempt. A trajectory whose solver fails still writes its
# case file (a failed solve is a result), so retries do not hide optimiser failures.
retries: 1

# What makes Snakemake rerun a job whose outputs exist: the same as profiles/default, so a
# cluster run and a local run of the same tree agree on what is up to date. We want exactly:
#   (a) a second run to do nothing,
#   (b) an edit of one config value to rerun only the jobs that use it (and their dependents),
#   (c) `touch src/perchpipe/liftingline.py` (or a git checkout that leaves bytes alone) to
#       rerun nothing, while a real edit of a module reruns the stages that run it.
# Config slices and code hashes reach every rule as `params:`, so `params` gives (b) and the
# code half of (c); `input` reruns a job whose set of input files changed; `software-env` a
# changed conda env (only with --use-conda); `mtime` because Snakemake 9 compares input and
# output times anyway (refined by checksums). `code` is left OUT on purpose: for `script:` rules
# it means "the adapter script is newer than the outputs", so a `touch` of workflow/scripts/*.py
# would rerun the stage; the adapters' content is in the code hash instead.
rerun-triggers: [mtime, params, input, software-env]
# As in profiles/default: checksums refine mtime for every artifact, not only those below 1 MB
# (a finer aero grid than the default passes 1 MB).
max-checksum-file-size: 64MB

# Resources of every job unless its rule or `set-resources` says otherwise. `runtime` is the
# Slurm time limit in minutes, `mem_mb` the memory asked for (sbatch --mem).
default-resources:
  # most jobs (polars, wing study, trim, stability, simulation, figures) take seconds to a minute
  # and a few hundred MB; 15 min and 2 GB leave a wide margin and still schedule quickly
  runtime: 15
  mem_mb: 2000
  # the rule's `threads` (1 everywhere in this workflow) is what the job may use
  cpus_per_task: threads
  # an expression, evaluated per job: the partition named in $PERCHPIPE_SLURM_PARTITION, or ""
  # for the cluster's default partition (the plugin then picks the one `sinfo` marks with *)
  slurm_partition: "__import__('os').environ.get('PERCHPIPE_SLURM_PARTITION', '')"
  # likewise $PERCHPIPE_SLURM_ACCOUNT, or "" to submit without -A (the plugin checks a given
  # account with sacctmgr/sshare, so leave it unset on a cluster without accounting)
  slurm_account: "__import__('os').environ.get('PERCHPIPE_SLURM_ACCOUNT', '')"

# The heavy rules, by name (workflow/rules/*.smk); `attempt` is 1, then 2 on the retry.
set-resources:
  # lifting-line table shards (workflow/rules/aero.smk, scattergather: aero.<component>.shards
  # jobs per table): the default grid takes seconds per shard, but the grids grow as a product
  # of four axes (10^6 rows ~ 70 s per core, more for a finer grid), so allow 30 min (60 on a retry)
  aero_table_shard:
    runtime: "30 * attempt"
    mem_mb: 4000
  # one trajectory case (workflow/rules/trajectory.smk, 21 on the default config): an IPOPT
  # solve of minutes (the morphing cases up to 6 min on one core, see the README), and CasADi's SX
  # graphs of the joint dive+climb NLP want memory. The rule itself asks for 30 min / 2 GB: a
  # slow node or a finer mesh would hit that limit.
  trajectory:
    runtime: "60 * attempt"
    mem_mb: 4000

# Plugin settings (snakemake-executor-plugin-slurm 2.x; `snakemake --help | grep -A3 slurm-`).
# Job status is read with squeue, not sacct: sacct needs Slurm's accounting database (slurmdbd),
# which many small clusters and the local test cluster (profiles/slurm/local-cluster.sh) lack.
# squeue only shows a finished job for MinJobAge seconds (slurm.conf, default 300 s): the plugin
# falls back to sacct if that is under 3 x slurm-init-seconds-before-status-checks, so keep
# MinJobAge >= 120 s with the default 40 s below (local-cluster.sh sets 600 s). On a cluster
# with working accounting, `--slurm-status-command sacct` gives failure reasons too.
slurm-status-command: squeue
# first status check 40 s after a submission (the plugin's default; then every 40-180 s)
slurm-init-seconds-before-status-checks: 40
# the Slurm logs of failed jobs stay in .snakemake/slurm_logs/ (successful ones are deleted)
slurm-logdir: .snakemake/slurm_logs
