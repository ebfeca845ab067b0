"""Reading real motion: BVH and CMU exponential-map files, Euler-angle unwrapping, resampling."""

from .angles import resample, unwrap_angles
from .bvh import read_bvh
from .expmap import read_expmap
from .skeleton import Joint, Skeleton, euler_matrix

__all__ = ["Joint", "Skeleton", "euler_matrix", "read_bvh", "read_expmap", "resample", "unwrap_angles"]
