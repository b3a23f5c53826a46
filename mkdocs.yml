# odec's manual: `mkdocs build --strict` turns docs/ into a static site (site/), and fails on a broken link between
# pages (tests/test_docs.py runs it).
site_name: odec
site_description: Real sand-grain shapes as overlapping discrete-element clumps, tested in LIGGGHTS
docs_dir: docs
site_dir: site
strict: true
theme: readthedocs
use_directory_urls: false
validation:
  links:
    not_found: warn
    absolute_links: warn
    unrecognized_links: warn
    anchors: warn
plugins:
  - search
  # the Python API reference (docs/reference/) is made from the numpydoc docstrings
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: numpy
            members_order: source
            filters: ["!^_"]
            show_source: false
            show_root_heading: true
            heading_level: 2
            merge_init_into_class: true
# the campaign reports' HTML twins of report.md stay files of the repository, not pages of the site
exclude_docs: |
  validation/**/report.html
nav:
  - Grains and descriptors: grains.md
  - ODEC clumps: clumps.md
  - Shape library: library.md
  - Direct shear (3D): shear.md
  - Quasi-2D shear: quasi2d.md
  - Shear protocols: protocols.md
  - Campaigns: campaigns.md
  - Performance: performance.md
  - Design: design.md
  - Python API:
      - Overview: api.md
      - Shape descriptors: reference/descriptors.md
      - Grains: reference/grains.md
      - Geometry: reference/geometry.md
      - Clumps: reference/clumps.md
      - Statistics: reference/stats.md
      - Shape library: reference/library.md
      - Shear tests: reference/shear.md
      - LIGGGHTS: reference/liggghts.md
      - Campaigns: reference/campaigns.md
      - Utilities: reference/utilities.md
  - Validation:
      - Overview: validation/README.md
      - Table 7.2 (3D): validation/table7_2/README.md
      - Table 7.1 (2D): validation/table7_1/README.md
      - The main job: validation/quick/README.md
      - Sample size: validation/rev/README.md
      - Sensitivity: validation/sensitivity/README.md
      - Calibration: validation/calibration/README.md
      - Generation by growth: validation/generation/README.md
      - Blind prediction: validation/prediction/README.md
      - Default protocol, 2D against 3D: validation/default/README.md
      - Peaks of the 2D discs: validation/peaks/README.md
      - Sub-spheres per clump: validation/clumps/README.md
      - Servo on the platen force's mean: validation/servo/README.md
      - Das's shape conversion: validation/conversion/README.md
      - Shear speed: validation/speed/README.md
      - Six assemblies of table 7.2: validation/assemblies/README.md
