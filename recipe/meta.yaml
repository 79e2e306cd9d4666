# conda-forge recipe for vertexmix (noarch: python).
#
# Built locally from this checkout:   conda build recipe/     (or: rattler-build build -r recipe/)
# For conda-forge/staged-recipes, replace the `source` section by the released sdist:
#   url: https://pypi.org/packages/source/v/vertexmix/vertexmix-{{ version }}.tar.gz
#   sha256: <sha256 of that file>
{% set name = "vertexmix" %}
{% set version = "0.1.0" %}

package:
  name: {{ name|lower }}
  version: {{ version }}

source:
  path: ..

build:
  noarch: python
  number: 0
  script: {{ PYTHON }} -m pip install . -vv --no-deps --no-build-isolation
  entry_points:
    - vertexmix = vertexmix.cli:main

requirements:
  host:
    - python >=3.10
    - pip
    - setuptools >=77
    - wheel
  run:
    - python >=3.10
    - numpy >=1.24
    - scipy >=1.10
    - numba >=0.58
    - h5py >=3.8
    - matplotlib-base >=3.7
    - tomli >=2.0  # [py<311]
  run_constrained:
    # the optional extras of pyproject.toml (experiment, cluster, export, movie, parquet)
    - scikit-image >=0.21
    - tifffile >=2023.7.10
    - roifile >=2023.5.12
    - distributed >=2024.1
    - meshio >=5.3
    - gsd >=3.0
    - pandas >=2.0
    - imageio >=2.31
    - imageio-ffmpeg >=0.4.9
    - pyarrow >=14

test:
  imports:
    - vertexmix
    - vertexmix.export
  commands:
    - pip check
    - vertexmix --help
    - vertexmix --version
  requires:
    - pip

about:
  home: https://arxiv.org/abs/1905.00657
  summary: "2D vertex models of two-cell-type confluent tissues: Brownian dynamics, T1 transitions, demixing analysis"
  description: |
    vertexmix simulates and analyses 2D vertex models of confluent tissues made of two
    cell types (Sahu et al., "Small-scale demixing in confluent biological tissues"):
    the vertex model with heterotypic line tension, Brownian dynamics with T1
    transitions, FIRE minimization and T1 energy barriers, demixing observables, and
    the analysis of microscopy data of co-cultured cells.
  license: MIT
  license_file: LICENSE

extra:
  recipe-maintainers: []  # GitHub handles of the maintainers, required by conda-forge
