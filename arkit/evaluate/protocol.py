"""Versioned, fixed occlusion protocols: which motion, how it is prepared, which windows.

A protocol is written down before any result is looked at, and never changed afterwards: a
changed protocol is a new version. :data:`PROTOCOL_V2` is the widened protocol of issue 15:
every activity of the shared motion-capture folder (walks, runs, jumps, hops, punches, waves,
basketball, soccer, the CMU AMC exercises and OpenSim gait), each sequence prepared the same way
and labelled with its activity group, so that results can be broken down per activity.

:func:`load_protocol` reads the sequences from the shared folder (``../shared/datasets/mocap``
beside the repository, or a folder you name); files that are missing are skipped, and so are
sequences too short to give a single window, each with a note saying so.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from .._validate import check_option
from ..errors import ArkitTypeError
from .limbs import limb_frame, limb_groups

__all__ = ["SequenceSpec", "OcclusionProtocol", "ProtocolData", "PROTOCOL_V2", "load_protocol", "default_root"]

log = logging.getLogger(__name__)

READERS = ("bvh", "bvh_tpose", "expmap", "amc", "mot")


@dataclass(frozen=True)
class SequenceSpec:
    """One sequence of a protocol: its file (relative to the mocap folder), activity and reader.

    ``reader`` is ``"bvh"``, ``"bvh_tpose"`` (a BVH whose first frame is the converter's T-pose,
    dropped), ``"expmap"`` (CMU exponential maps, T-pose row dropped, converted to ZYX Euler
    angles), ``"amc"`` or ``"mot"`` (OpenSim).
    """

    path: str
    activity: str
    reader: str
    source: str

    def __post_init__(self) -> None:
        check_option(self.reader, "reader", READERS)

    @property
    def name(self) -> str:
        return Path(self.path).stem


@dataclass(frozen=True)
class OcclusionProtocol:
    """A fixed occlusion protocol (see :data:`PROTOCOL_V2`).

    Attributes
    ----------
    version : str
    sequences : tuple of SequenceSpec
    excluded : tuple of (path, reason)
        Files of the shared folder that are deliberately left out, and why.
    fps : int
        Every sequence is resampled to this rate; seeds and gaps are counted in its frames.
    seed_seconds : float
        The seed (the history a predictor fits on with ``history="seed"``); windows start after it.
    gap_seconds : tuple of float
        The gap lengths.
    limbs : tuple of str
        The limbs hidden in turn (:func:`~arkit.evaluate.limb_groups` names).
    step : int
        Frames between consecutive window starts.
    histories : tuple of str
        The ``history`` settings of :func:`~arkit.evaluate.occlusion_benchmark` to run causally.
    offline_histories : tuple of str
        The same for ``mode="offline"``, where ``history`` applies on both sides of the gap.
    n_boot, bootstrap_seed : int
        Bootstrap resamples (over windows) and their seed.
    preparation : str
        How each sequence is prepared, in words.
    """

    version: str
    sequences: tuple
    excluded: tuple
    fps: int
    seed_seconds: float
    gap_seconds: tuple
    limbs: tuple
    step: int
    histories: tuple = ("seed", "all")
    offline_histories: tuple = ("all",)
    n_boot: int = 2000
    bootstrap_seed: int = 0
    preparation: str = ""

    @property
    def seed_frames(self) -> int:
        return int(round(self.seed_seconds * self.fps))

    @property
    def gaps(self) -> tuple[int, ...]:
        return tuple(int(round(g * self.fps)) for g in self.gap_seconds)

    @property
    def activities(self) -> tuple[str, ...]:
        return tuple(dict.fromkeys(s.activity for s in self.sequences))


def _specs() -> tuple[SequenceSpec, ...]:
    S = SequenceSpec
    specs = [
        S("cmu_bvh/01_01.bvh", "jump", "bvh_tpose", "cmu_bvh"),  # playground: forward jumps, turn around
        S("cmu_bvh/02_01.bvh", "walk", "bvh", "cmu_bvh"),
        S("cmu_bvh/131_01.bvh", "walk", "bvh", "cmu_bvh"),  # start, walk, stop ("Michael Jackson" style)
        S("cmu_bvh/131_03.bvh", "hop", "bvh", "cmu_bvh"),
        S("cmu_bvh_iclone_retarget/002_03.bvh", "run", "bvh", "cmu_iclone"),
        S("cmu_bvh_iclone_retarget/007_01.bvh", "walk", "bvh", "cmu_iclone"),
    ]
    expmap = [("walking", "walk", range(2, 6)), ("running", "run", range(1, 6)), ("jumping", "jump", range(1, 6)),
              ("basketball", "basketball", range(1, 6)), ("soccer", "soccer", range(1, 6))]
    for stem, activity, numbers in expmap:
        specs += [S(f"cmu_expmap/train/{stem}_{i}.txt", activity, "expmap", "cmu_expmap") for i in numbers]
    specs.append(S("cmu_expmap/train/directing_traffic_1.txt", "wave", "expmap", "cmu_expmap"))
    specs.append(S("cmu_amc/13_29.amc", "exercise", "amc", "cmu_amc"))
    bandai = [("dataset-1_walk_normal_001", "walk"), ("dataset-2_walk_normal_001", "walk"),
              ("dataset-2_run_normal_001", "run"), ("dataset-2_run_normal_002", "run"),
              ("dataset-1_punch_normal_001", "punch"), ("dataset-1_bye_normal_001", "wave"),
              ("dataset-2_wave-right-hand_normal_001", "wave"), ("dataset-2_wave-both-hands_normal_001", "wave")]
    specs += [S(f"bandai_namco/{stem}.bvh", activity, "bvh", "bandai") for stem, activity in bandai]
    specs += [S("opensim_ik/gait2392_subject01_walk1_ik.mot", "walk", "mot", "opensim"),
              S("opensim_ik/hamner_subject02_running_ik.mot", "run", "mot", "opensim")]
    return tuple(specs)


#: The widened occlusion protocol of issue 15, fixed before any of its results was looked at.
PROTOCOL_V2 = OcclusionProtocol(
    version="2",
    sequences=_specs(),
    excluded=(
        ("cmu_expmap/train/walking_1.txt", "it is CMU 02_01 itself (cmu_bvh/02_01.bvh), so one walk would count twice"),
        ("cmu_amc/mocap6.mat", "10 fps, 12 zero-mean channels; resampled to 30 fps its frames would be "
                               "interpolated, not measured, which favours interpolating fillers; its 13_29 "
                               "is read from the 120 fps AMC file instead"),
    ),
    fps=30,
    seed_seconds=2.0,
    gap_seconds=(0.2, 0.5, 1.0),
    limbs=("right arm", "left leg"),
    # a window every second: 360 windows at 0.2 s over both limbs, so that causal and offline
    # runs of the benchmark fit in about 15 minutes on 2 cores (chosen for cost, before any result)
    step=30,
    histories=("seed", "all"),
    # offline filling cleans a recording: the filler sees every frame before and after the gap
    offline_histories=("all",),
    n_boot=2000,
    bootstrap_seed=0,
    preparation=("read (T-pose frames dropped); the limbs' rotation channels kept "
                 "(arkit.evaluate.limb_frame); whole-turn jumps unwrapped (arkit.unwrap_angles); "
                 "resampled to 30 fps (arkit.resample); channels that never move dropped. "
                 "Euler flips that are not whole turns (gimbal-branch changes near 180 deg) stay in the data."),
)


@dataclass(frozen=True, eq=False)
class ProtocolData:
    """The prepared sequences of a protocol.

    Attributes
    ----------
    protocol : OcclusionProtocol
    names : list of str
    frames : list of DataFrame
        Limb channels at ``protocol.fps``, one per name; only sequences long enough for a window.
    activity, source : dict name -> str
    groups : dict limb -> channel names
        The hidden groups over the union of the frames' columns.
    notes : list of str
        What was skipped and why (missing files, sequences too short for a window).
    """

    protocol: OcclusionProtocol
    names: list = field(default_factory=list)
    frames: list = field(default_factory=list)
    activity: dict = field(default_factory=dict)
    source: dict = field(default_factory=dict)
    groups: dict = field(default_factory=dict)
    notes: list = field(default_factory=list)


def default_root() -> Path:
    """``../shared/datasets/mocap`` beside the repository that holds this package."""
    return Path(__file__).resolve().parents[3] / "shared" / "datasets" / "mocap"


def _read(spec: SequenceSpec, path: Path) -> pd.DataFrame:
    from ..io import read_bvh, read_expmap
    from ..io.amc import read_amc
    from ..io.table import read_angles

    if spec.reader == "expmap":
        return read_expmap(path, euler="ZYX", drop_tpose=True)
    if spec.reader == "amc":
        return read_amc(path)
    if spec.reader == "mot":
        return read_angles(path)
    return read_bvh(path, drop_tpose=spec.reader == "bvh_tpose")


def prepare(frame: pd.DataFrame, fps: float) -> pd.DataFrame:
    """A read sequence as the protocols use it: limbs, unwrapped, at ``fps``, moving channels only."""
    from ..io import resample, unwrap_angles

    limbs = unwrap_angles(limb_frame(frame))
    if limbs.attrs["frame_rate"] != fps:
        limbs = resample(limbs, fps)
    return limbs[[c for c in limbs.columns if np.ptp(limbs[c].to_numpy()) > 1e-6]]


def load_protocol(protocol: OcclusionProtocol = PROTOCOL_V2, root=None) -> ProtocolData:
    """Read and prepare a protocol's sequences from the shared motion-capture folder.

    Parameters
    ----------
    protocol : OcclusionProtocol
    root : path, optional
        The ``mocap`` folder; default :func:`default_root`. A folder or file that is missing is
        skipped with a note, never an error (the data are not redistributable with arkit).

    Returns
    -------
    ProtocolData

    Examples
    --------
    >>> data = load_protocol(root="/nonexistent")
    >>> data.frames, data.notes[0][:27]
    ([], 'shared data not found: /non')
    """
    if not isinstance(protocol, OcclusionProtocol):
        raise ArkitTypeError(f"protocol must be an OcclusionProtocol such as PROTOCOL_V2, got {type(protocol).__name__}")
    root = default_root() if root is None else Path(root)
    out = ProtocolData(protocol)
    if not root.is_dir():
        out.notes.append(f"shared data not found: {root}")
        return out
    need = protocol.seed_frames + min(protocol.gaps)
    for spec in protocol.sequences:
        path = root / spec.path
        if not path.is_file():
            out.notes.append(f"skipped (not found): {spec.path}")
            continue
        frame = prepare(_read(spec, path), protocol.fps)
        if len(frame) < need:
            out.notes.append(f"no window: {spec.path} ({spec.activity}) has {len(frame)} frames at "
                             f"{protocol.fps} fps, fewer than seed + shortest gap ({need})")
            continue
        out.names.append(spec.name)
        out.frames.append(frame)
        out.activity[spec.name] = spec.activity
        out.source[spec.name] = spec.source
    if out.frames:
        columns = list(dict.fromkeys(c for f in out.frames for c in f.columns))
        out.groups.update(limb_groups(columns, protocol.limbs))
    return out
