"""The one rule by which every reader turns a file's bytes into lines of text.

- Encoding: UTF-8, with or without a byte-order mark; UTF-16 when the file starts with a
  UTF-16 byte-order mark (Windows' "Unicode text"); anything else is read as Latin-1, in
  which every byte is a character, so an accented joint name from an old exporter never
  stops a read (numbers are ASCII in every one of these encodings).
- Line ends: ``\\n``, ``\\r\\n`` and ``\\r`` alike.
- Blank lines (empty or whitespace only) before the first line of content and after the
  last are ignored.
"""

from __future__ import annotations

import codecs

__all__ = ["decode", "content_lines"]


def decode(raw: bytes) -> str:
    """Text of a file's bytes by the rule above, with ``\\n`` line ends.

    Examples
    --------
    >>> decode(b"\\xef\\xbb\\xbftime,a\\r\\n0,1\\r\\n")
    'time,a\\n0,1\\n'
    >>> decode("time,\\u00e9".encode("utf-16"))
    'time,é'
    """
    if raw.startswith((codecs.BOM_UTF16_LE, codecs.BOM_UTF16_BE)):
        try:
            text = raw.decode("utf-16")
        except UnicodeDecodeError:
            text = raw.decode("latin-1")
    else:
        try:
            text = raw.decode("utf-8-sig")
        except UnicodeDecodeError:
            text = raw.decode("latin-1")
    return text.replace("\r\n", "\n").replace("\r", "\n")


def content_lines(text: str) -> tuple[list[str], int]:
    """The lines from the first to the last that hold anything, and the number of lines before.

    Examples
    --------
    >>> content_lines("\\n  \\ntime,a\\n0,1\\n\\n")
    (['time,a', '0,1'], 2)
    """
    lines = text.split("\n")
    start = 0
    while start < len(lines) and not lines[start].strip():
        start += 1
    end = len(lines)
    while end > start and not lines[end - 1].strip():
        end -= 1
    return lines[start:end], start
