"""`features: {kind: tag}` (issue 34): a square ArUco or AprilTag marker, read as the four
coplanar points of its corners.

    features: {kind: tag, dictionary: aruco_4x4_50, id: 7, size: 0.08}
    features: {kind: tag, dictionary: apriltag_36h11, id: 3, size: 0.1, frame: world,
               pose: {xyz: [0.5, 0.1, 0.0], rpy: [3.14159, 0, 0]}}

The corners are in the order of OpenCV's ArucoDetector: top-left, top-right, bottom-right,
bottom-left of the marker's bitmap, and `size` is the side of the black square (OpenCV's
markerLength).  The marker lies on the face z = 0 of its frame, centred at the origin, seen from
-z (the convention of every coplanar feature here: the camera looks along the frame's +z), its
bitmap upright when the frame's x runs right and its y down in the image.  So the corners are
(-s/2, -s/2), (s/2, -s/2), (s/2, s/2), (-s/2, s/2): OpenCV's marker frame (x right, y up, z
towards the viewer) turned half a turn about x.
"""

from __future__ import annotations

from nfgen.spec.model import CoplanarPoints, Tag
from nfgen.spec.reader import Reader
from nfgen.spec.source import Located

#: dictionary -> (OpenCV's constant, number of markers).
DICTIONARIES = {
    "apriltag_36h11": ("DICT_APRILTAG_36h11", 587),
    "aruco_4x4_50": ("DICT_4X4_50", 50),
    "aruco_5x5_100": ("DICT_5X5_100", 100),
    "aruco_6x6_250": ("DICT_6X6_250", 250),
    "aruco_original": ("DICT_ARUCO_ORIGINAL", 1024),
}


def tag_corners(size: float) -> tuple[tuple[float, float], ...]:
    h = size / 2
    return ((-h, -h), (h, -h), (h, h), (-h, h))


def read_tag(r: Reader, node: Located, frame_and_pose) -> CoplanarPoints:
    m = r.mapping(node, "features", ["kind", "dictionary", "id", "size"], ["frame", "pose"])
    name = r.string(m["dictionary"], "features.dictionary")
    if name not in DICTIONARIES:
        r.fail(m["dictionary"].mark, "features.dictionary", f"unknown tag dictionary {name!r}",
               f"write one of {', '.join(DICTIONARIES)}")
    count = DICTIONARIES[name][1]
    marker = r.integer(m["id"], "features.id", ge=0, le=count - 1)
    size = r.number(m["size"], "features.size", gt=0.0, le=10.0, what="the side of the marker's black square in metres")
    world_pose = frame_and_pose(m)
    return CoplanarPoints(points=tag_corners(size), world_pose=world_pose, tag=Tag(name, marker, size))
