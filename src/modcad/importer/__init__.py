"""Import designs and gaits from the SMORES lab's original design tool (``.conf``, ``.struct``,
``.gait``, ``.control``) into ordinary modcad configurations and behaviors."""

from modcad.importer.legacy import IMPORTABLE, Group, Imported, import_file

__all__ = ["IMPORTABLE", "Group", "Imported", "import_file"]
