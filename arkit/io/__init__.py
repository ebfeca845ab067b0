"""Reading real motion: BVH and CMU exponential-map files, Euler-angle unwrapping, resampling."""

from .angles import resample, unwrap_angles
from .bvh import read_bvh
from .expmap import read_expmap
from .skeleton import Joint, Skeleton, euler_matrix
from .table import read_angles, read_angles_csv

__all__ = ["Joint", "Skeleton", "euler_matrix", "read_angles", "read_angles_csv", "read_bvh", "read_expmap", "resample", "unwrap_angles"]
