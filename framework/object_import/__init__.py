"""Any folder of meshes is an object set (issue 24): ``mantra objects import``.

:func:`import_folder` turns a folder of meshes (OBJ, STL, PLY, GLB; optionally collision
meshes, a URDF or MJCF per object, sidecar YAMLs and licence files) into a manifest that
every command taking an object reads (``--objects set.yaml``): real-world scale, convex
collision parts, mass, settled rest poses, licence and provenance per object.

- :mod:`~mantra.object_import.folder`: which files make which object;
- :mod:`~mantra.object_import.geometry`: units, collision parts, volume;
- :mod:`~mantra.object_import.descriptions`: a URDF's or MJCF's geometry;
- :mod:`~mantra.object_import.rest_poses`: drops onto the table, settled and grouped;
- :mod:`~mantra.object_import.importer`: one object, and the whole set written safely.
"""

from mantra.object_import.importer import (
    ImportedObject,
    ImportOptions,
    ImportResult,
    import_folder,
    objects_folder_of,
)

__all__ = ["ImportOptions", "ImportResult", "ImportedObject", "import_folder",
           "objects_folder_of"]
