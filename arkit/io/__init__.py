"""Reading and writing real motion: BVH, CMU exponential-map and CSV files, channel names,
Euler-angle unwrapping, resampling."""

from .angles import resample, unwrap_angles
from .bvh import read_bvh
from .expmap import read_expmap
from .skeleton import Joint, Skeleton, euler_matrix
from .channels import channel_parts, resolve_channel, resolve_channels
from .table import read_angles, read_angles_csv
from .write import write_angles

__all__ = ["Joint", "Skeleton", "channel_parts", "euler_matrix", "read_angles", "read_angles_csv", "read_bvh",
           "read_expmap", "resample", "resolve_channel", "resolve_channels", "unwrap_angles", "write_angles"]
