# Conda environment of every perchpipe rule (used only with `snakemake --use-conda`).
# pip is the primary install (`make reproduce`: requirements.lock + `pip install -e .`); this file
# mirrors pyproject.toml so that `snakemake --lint` passes and conda users can run the workflow.
name: perchpipe
channels:
  - conda-forge
  - nodefaults
dependencies:
  - python=3.11
  - pip
  - numpy
  - scipy
  - pandas
  - pyarrow
  - matplotlib
  - pyyaml
  - jsonschema
  - pip:
      - neuralfoil
      - aerosandbox
      - -e ../..
