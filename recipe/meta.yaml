# conda-forge recipe for vertexmix (noarch: python), in the form conda-forge/staged-recipes
# takes (recipes/vertexmix/meta.yaml there).
#
# PLACEHOLDERS, to fill in only once vertexmix {{ version }} is released:
#   * source.url: the sdist on PyPI. It follows PyPI's usual address, but no release has been
#     uploaded yet, so it does not resolve;
#   * source.sha256: the SHA-256 of that sdist (`sha256sum vertexmix-X.Y.Z.tar.gz`);
#   * extra.recipe-maintainers: the GitHub handles of the people who will maintain the
#     feedstock (conda-forge needs at least one).
# Until then the linter refuses the sha256 and the maintainer list; nothing else.
#
# To build from this checkout instead (no release needed), replace the `source` section by
#   source:
#     path: ..
# and run `conda build recipe/` (or `rattler-build build -r recipe/`).
#
# noarch: python has no selectors (conda-forge's rule). Python's lower bound is python_min,
# set here to requires-python of pyproject.toml (3.10), used in host, run and test as
# conda-forge's noarch recipes do. tomli is only needed on Python 3.10 (pyproject.toml has
# `tomli; python_version < "3.11"`); a noarch package cannot say so, so it is a run
# dependency everywhere (a small pure-Python package).
{% set name = "vertexmix" %}
{% set version = "0.1.0" %}
{% set python_min = "3.10" %}

package:
  name: {{ name|lower }}
  version: {{ version }}

source:
  url: https://pypi.org/packages/source/{{ name[0] }}/{{ name }}/{{ name }}-{{ version }}.tar.gz  # PLACEHOLDER until the release
  sha256: PLACEHOLDER-sha256-of-the-released-sdist

build:
  noarch: python
  number: 0
  script: {{ PYTHON }} -m pip install . -vv --no-deps --no-build-isolation
  entry_points:
    - vertexmix = vertexmix.cli:main

requirements:
  host:
    - python {{ python_min }}
    - pip
    - setuptools >=77
    - wheel
  run:
    - python >={{ python_min }}
    - numpy >=1.24
    - scipy >=1.10
    - numba >=0.58
    - h5py >=3.8
    - matplotlib-base >=3.7
    - tomli >=2.0
  run_constrained:
    # the optional extras of pyproject.toml (experiment, cluster, export, movie, parquet, gpu)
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
    - numba-cuda >=0.30

test:
  imports:
    - vertexmix
    - vertexmix.export
  commands:
    - pip check
    - vertexmix --help
    - vertexmix --version
  requires:
    - python {{ python_min }}
    - pip

about:
  # No public repository or documentation site exists yet: home is the paper the package
  # implements; add dev_url and doc_url when they exist.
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
  recipe-maintainers:
    - PLACEHOLDER-github-handle  # the feedstock's maintainers (at least one), before submitting
