site_name: thermoflutter
site_description: Thermal flutter of spacecraft booms, co-simulated with FMI 2.0 FMUs
docs_dir: docs
site_dir: site  # git-ignored; scripts/docs.sh builds here
strict: true
theme:
  name: mkdocs
exclude_docs: |
  *.py

nav:
  - Home: index.md
  - Sign conventions and frames: conventions.md
  - Coupling algorithms: coupling.md
  - Thermal-flutter growth rates: stability.md
  - The boom on a spacecraft: spacecraft.md
  - Composite cross sections: sections.md
  - Ko & Kim reproduced, figure by figure: paper.md
  - Theory and derivations: theory.md
  - Verification cases: verification.md
  - Parameters: parameters.md
  - Running the FMUs in any FMI host: hosts.md
  - Where the time goes: performance.md
  # filled by the hook with the pages docs/gen_api.py writes to docs/api/ (one per package)
  - API reference: []

hooks:
  - docs/gen_api.py

markdown_extensions:
  - toc:
      permalink: true
  - tables
  - admonition
  - attr_list  # explicit heading anchors ({#t1}) of docs/theory.md

plugins:
  - search
  - autorefs
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          # the source roots of pyproject.toml ([tool.setuptools.packages.find] where); the hook checks this
          paths: [src, master, fmus/thermal, fmus/structure, fmus/bus, fmus/common]
          options:
            # Sphinx roles of the docstrings (:class:`X`) -> cross-references (docs/gen_api.py)
            extensions:
              - docs/gen_api.py:SphinxRoles
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            heading_level: 2
            members_order: source
            show_signature_annotations: true
            separate_signature: true
            merge_init_into_class: true
            show_if_no_docstring: true  # the API pages list every public object
