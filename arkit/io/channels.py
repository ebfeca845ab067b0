"""One way to name a channel: ``(joint, channel)``, ``"joint/channel"``, ``"joint_channel"`` or a joint.

arkit meets channels under three spellings: :func:`arkit.read_bvh` gives MultiIndex columns
``("RightArm", "Xrotation")``, the command line flattens them to ``"RightArm/Xrotation"``,
and CSV files (the bundled ones among them) often say ``"RightUpLeg_Xrotation"``. Every
place that takes a channel name (the API, the CLI, CSV columns) resolves it here, so all
three spellings name the same column whatever the frame's own spelling is, and a bare joint
name (``"RightUpLeg"``) means all of that joint's rotation channels, in column order.

A name that matches nothing raises :class:`arkit.errors.UnknownNameError` with the closest
names (:func:`difflib.get_close_matches`).
"""

from __future__ import annotations

import difflib
from collections.abc import Hashable, Iterable

import pandas as pd

from ..errors import ArkitTypeError, UnknownNameError

__all__ = ["channel_parts", "resolve_channel", "resolve_channels"]


def channel_parts(label: Hashable) -> tuple[str | None, str]:
    """``(joint, channel)`` of a column label; ``joint`` is None for a label that names no joint.

    A 2-tuple is ``(joint, channel)``; a string splits at its last ``/``, else at its last
    ``_`` (``"Right_Up_Leg_Xrotation"`` is joint ``Right_Up_Leg``).

    Examples
    --------
    >>> channel_parts(("RightArm", "Xrotation")), channel_parts("RightUpLeg_Xrotation")
    (('RightArm', 'Xrotation'), ('RightUpLeg', 'Xrotation'))
    >>> channel_parts("arm")
    (None, 'arm')
    """
    if isinstance(label, tuple):
        if len(label) == 2:
            return str(label[0]), str(label[1])
        return (None, "/".join(map(str, label))) if label else (None, "")
    text = str(label)
    for sep in ("/", "_"):
        joint, found, channel = text.rpartition(sep)
        if found and joint and channel:
            return joint, channel
    return None, text


def _spellings(label: Hashable) -> set[str]:
    joint, channel = channel_parts(label)
    names = {label if isinstance(label, str) else "/".join(map(str, label)) if isinstance(label, tuple)
             else str(label)}
    if joint is not None:
        names |= {f"{joint}/{channel}", f"{joint}_{channel}"}
    return names


def _as_text(want) -> str:
    if isinstance(want, tuple):
        return "/".join(map(str, want))
    return str(want)


def _is_rotation(label) -> bool:
    return "rotation" in channel_parts(label)[1].lower()


def resolve_channel(columns: Iterable[Hashable], want, *, name: str = "channel") -> list:
    """The column labels that ``want`` names: one column, or a joint's rotation channels.

    Parameters
    ----------
    columns : Index or iterable of labels
        The frame's columns (flat strings or ``(joint, channel)`` tuples).
    want : str or tuple
        A column label as it is, ``(joint, channel)``, ``"joint/channel"``,
        ``"joint_channel"``, or a joint name.
    name : str
        The argument's name, for the error message.

    Returns
    -------
    list
        The matching labels, as they are spelled in ``columns``.

    Raises
    ------
    UnknownNameError
        When nothing matches; the message lists the closest names.

    Examples
    --------
    >>> cols = pd.MultiIndex.from_tuples([("Hips", "Xposition"), ("Hips", "Zrotation"),
    ...                                   ("Hips", "Xrotation"), ("RightArm", "Xrotation")])
    >>> resolve_channel(cols, "RightArm_Xrotation")
    [('RightArm', 'Xrotation')]
    >>> resolve_channel(cols, "Hips")
    [('Hips', 'Zrotation'), ('Hips', 'Xrotation')]
    >>> resolve_channel(["RightUpLeg_Xrotation"], ("RightUpLeg", "Xrotation"))
    ['RightUpLeg_Xrotation']
    """
    labels = list(columns)
    if not isinstance(want, (str, tuple)):
        if any(want == c for c in labels if not isinstance(c, (str, tuple))):
            return [want]
        raise ArkitTypeError(f"{name} must be a column name (a string or a (joint, channel) tuple), got {want!r}")
    for label in labels:  # the label exactly as it is spelled
        if isinstance(label, type(want)) and label == want:
            return [label]
    text = _as_text(want)
    found = [label for label in labels if text in _spellings(label)]
    if len(found) > 1:
        raise UnknownNameError(f"{name} {text!r} is ambiguous: it names {[_as_text(c) for c in found]}; "
                               "use the column's own spelling")
    if found:
        return found
    if isinstance(want, str):
        joint = [label for label in labels if channel_parts(label)[0] == want]
        rotations = [label for label in joint if _is_rotation(label)]
        if rotations:
            return rotations
        if joint:
            raise UnknownNameError(f"{name} {want!r} is a joint with no rotation channel; name one of its "
                                   f"channels: {[_as_text(c) for c in joint][:8]}")
    raise UnknownNameError(_unknown(text, labels, name))


def _unknown(text: str, labels: list, name: str) -> str:
    spelled = [_as_text(c) for c in labels]
    joints = list(dict.fromkeys(j for j, _ in map(channel_parts, labels) if j is not None))
    close = difflib.get_close_matches(text, spelled + joints, n=5, cutoff=0.6)
    if not close:  # compare without case and separators: "rightarm xrotation"
        key = {s.lower().replace("_", "/"): s for s in spelled + joints}
        close = [key[k] for k in difflib.get_close_matches(text.lower().replace("_", "/"), list(key), n=5,
                                                           cutoff=0.6)]
    hint = f"did you mean {close}?" if close else f"the {len(spelled)} channels begin {spelled[:4]}"
    return f"unknown {name} {text!r}; {hint}"


def resolve_channels(columns: Iterable[Hashable], wanted, *, name: str = "channels") -> list:
    """Resolve several names (see :func:`resolve_channel`), keeping order and dropping repeats.

    ``wanted`` may be one name (a string or a tuple) or a list of them.

    Examples
    --------
    >>> resolve_channels(["a_Xrotation", "a_Yrotation", "b_Xrotation"], ["b/Xrotation", "a"])
    ['b_Xrotation', 'a_Xrotation', 'a_Yrotation']
    """
    labels = list(columns)
    if isinstance(wanted, (str, tuple)):
        wanted = [wanted]
    elif isinstance(wanted, pd.Index):
        wanted = list(wanted)
    elif not isinstance(wanted, Iterable):
        raise ArkitTypeError(f"{name} must be a channel name or a list of them, got {wanted!r}")
    out = []
    for want in wanted:
        out += resolve_channel(labels, want, name=name.rstrip("s") if name.endswith("s") else name)
    return list(dict.fromkeys(out))
