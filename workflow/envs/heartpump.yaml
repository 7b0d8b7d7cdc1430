# Conda environment for --use-conda runs (CI and the README install with pip instead).
channels: [conda-forge]
dependencies:
  - python=3.11
  - numpy
  - pyfftw
  - numba
  - xarray
  - netcdf4
  - pandas
  - matplotlib
  - pyyaml
  - tqdm
  - pip
  - pip:
      - -e ../..
