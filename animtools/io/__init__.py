"""File formats: the PC2 point cache.

PC2 point caches: the format Blender's Mesh Cache modifier plays back
---------------------------------------------------------------------
``PC2Writer``, ``PC2Header``, ``read_pc2``, ``read_pc2_header``, ``merge_pc2``, ``MAGIC``
"""

from ._pc2 import (
    PC2Writer,
    PC2Header,
    read_pc2,
    read_pc2_header,
    merge_pc2,
    MAGIC,
)

__all__ = [
    "PC2Writer",
    "PC2Header",
    "read_pc2",
    "read_pc2_header",
    "merge_pc2",
    "MAGIC",
]
