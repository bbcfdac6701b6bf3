"""Reading an XML description file (URDF, SRDF) with one-line errors naming the file."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path


def read_xml(path: str | Path, kind: str) -> ET.Element:
    """The root element of the XML file ``path``; a missing or malformed file is an
    :class:`~ega.errors.InputError` naming the file and ``kind`` (e.g. ``"urdf"``)."""
    from ega.errors import InputError

    path = Path(path)
    if not path.is_file():
        raise InputError(str(path), kind, "no such file")
    try:
        return ET.parse(path).getroot()
    except ET.ParseError as exc:
        raise InputError(str(path), kind, f"not XML: {exc}") from None
