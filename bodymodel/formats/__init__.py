"""Motion files: our .npz and .csv, BVH and ASF/AMC mocap retargeted onto the body
(name maps, source skeletons), JSON and MJCF-keyframe exports (docs/formats.md)."""

from bodymodel.formats.acclaim import read_acclaim, read_asf
from bodymodel.formats.bvh import bvh_text, read_bvh, save_bvh
from bodymodel.formats.exports import load_motion_json, save_motion_json, save_motion_mjcf
from bodymodel.formats.motion_files import (
    load_motion,
    load_motion_csv,
    load_motion_npz,
    save_motion,
    save_motion_csv,
    save_motion_npz,
)
from bodymodel.formats.name_maps import (
    BUILTIN_MAPS,
    NameMap,
    detect_map,
    get_map,
    load_name_map,
)
from bodymodel.formats.retarget import ImportResult, RetargetQuality, import_motion, retarget
from bodymodel.formats.source_skeleton import SourceSkeleton

__all__ = [
    "BUILTIN_MAPS",
    "ImportResult",
    "NameMap",
    "RetargetQuality",
    "SourceSkeleton",
    "bvh_text",
    "detect_map",
    "get_map",
    "import_motion",
    "load_motion",
    "load_motion_csv",
    "load_motion_json",
    "load_motion_npz",
    "load_name_map",
    "read_acclaim",
    "read_asf",
    "read_bvh",
    "retarget",
    "save_bvh",
    "save_motion",
    "save_motion_csv",
    "save_motion_json",
    "save_motion_mjcf",
    "save_motion_npz",
]
