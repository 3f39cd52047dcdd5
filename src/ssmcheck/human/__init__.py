"""Recorded human motion: capsule traces, file formats, gaps, queries and prediction.

The verifier samples a trace offline (:meth:`HumanTrace.sample`); the controller measures it
causally with latency (:meth:`HumanTrace.measure`) and predicts with constant velocity
(:func:`predict`). Files: canonical CSV (:mod:`.canonical_csv`), Vicon Nexus "Objects"
exports (:mod:`.vicon`), OptiTrack Motive CSV (:mod:`.motive`), C3D (:mod:`.c3d`) and ROS 2
bags (:mod:`.ros_bag`), all read by :func:`load_human_trace`; the keypoint formats share
:class:`KeypointRecording` (:mod:`.keypoints`).
"""

from ssmcheck.human.canonical_csv import (
    format_canonical_csv,
    read_canonical_csv,
    write_canonical_csv,
)
from ssmcheck.human.files import convert_human_trace, detect_format, load_human_trace
from ssmcheck.human.gaps import Gap, GapPolicy
from ssmcheck.human.inspect import TraceSummary, inspect_human_file, summarize_trace
from ssmcheck.human.keypoints import KeypointRecording, keypoints_to_trace
from ssmcheck.human.skeleton import (
    DEFAULT_SKELETON,
    SegmentSpec,
    Skeleton,
    load_skeleton,
    skeleton_from_mapping,
)
from ssmcheck.human.trace import HumanCapsules, HumanTrace, predict
from ssmcheck.human.transform import (
    DEFAULT_TRANSFORM,
    RigidTransform,
    load_transform,
    transform_from_mapping,
)
from ssmcheck.human.vicon import ViconExport, read_vicon_objects, vicon_to_trace

__all__ = [
    "DEFAULT_SKELETON",
    "DEFAULT_TRANSFORM",
    "Gap",
    "GapPolicy",
    "HumanCapsules",
    "HumanTrace",
    "KeypointRecording",
    "RigidTransform",
    "SegmentSpec",
    "Skeleton",
    "TraceSummary",
    "ViconExport",
    "convert_human_trace",
    "detect_format",
    "format_canonical_csv",
    "inspect_human_file",
    "keypoints_to_trace",
    "load_human_trace",
    "load_skeleton",
    "load_transform",
    "predict",
    "read_canonical_csv",
    "read_vicon_objects",
    "skeleton_from_mapping",
    "summarize_trace",
    "transform_from_mapping",
    "vicon_to_trace",
    "write_canonical_csv",
]
