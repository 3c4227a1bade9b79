site_name: convexdecomp
site_description: Convex shape decomposition (Liu, Liu & Latecki, CVPR 2010) and beyond
docs_dir: docs
site_dir: site
strict: true
nav:
  - Home: index.md
  - 2D usage: usage.md
  - 3D, point sets, n-D grids: 3d.md
  - Whole datasets: batch.md
  - File formats: formats.md
  - Benchmarks: benchmarks.md
  - How it works: design.md
  - Known limitations: limitations.md
  - API reference: api.md
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            heading_level: 3
            members_order: source
            show_signature_annotations: true
            separate_signature: true
validation:
  links:
    not_found: warn
    anchors: warn
    unrecognized_links: warn
