"""Which packages the wheel holds; everything else is in pyproject.toml.

Two top-level packages: the toolbox, ``beltsync``, and the paper's application beside
it, ``beltsync_assembly_line`` (``beltsync*`` finds both; the application registers
itself through the entry points declared in pyproject.toml).

The repository keeps the composite blocks, diagrams and studies at its top level
(``blocks/``, ``diagrams/``, ``studies/``). The wheel ships them as the data packages
``beltsync._data.blocks`` etc. by mapping those package names onto the top-level
folders, so nothing is copied by hand; ``beltsync.resources`` finds them either way.
"""

from setuptools import find_namespace_packages, setup

DATA = {"blocks": "blocks", "diagrams": "diagrams", "diagrams.examples": "diagrams/examples",
        "studies": "studies"}

setup(
    packages=find_namespace_packages("src", include=["beltsync*"]) + [f"beltsync._data.{name}" for name in DATA],
    package_dir={"": "src", **{f"beltsync._data.{name}": folder
                               for name, folder in DATA.items()}},
    package_data={"beltsync": ["py.typed", "schemas/*.json", "view/assets/*"],
                  "beltsync_assembly_line": ["paper/data/*.csv", "paper/data/*.md"],
                  **{f"beltsync._data.{name}": ["*.yaml"] for name in DATA}},
)
