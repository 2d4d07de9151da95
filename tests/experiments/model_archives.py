"""Editing model files in tests: a member replaced inside a valid zip, and the checksum
recomputed by hand (what someone who edits a file and knows the format would do), so
that the checks behind the checksum can be tested too."""

from __future__ import annotations

import hashlib
import io
import json
import zipfile
from pathlib import Path

from exogen.experiments.model_file import METADATA_MEMBER


def rezipped(original: bytes, member: str, content: bytes) -> bytes:
    """The model file with one member's bytes replaced (a valid zip around them)."""
    packed = io.BytesIO()
    with zipfile.ZipFile(io.BytesIO(original)) as source, zipfile.ZipFile(packed, "w") as out:
        for info in source.infolist():
            data = content if info.filename == member else source.read(info.filename)
            out.writestr(info, data)
    return packed.getvalue()


def hand_checksum(members: dict[str, bytes], metadata: dict[str, object]) -> str:
    """The checksum as docs/reliability.md defines it, computed here from the members."""
    digest = hashlib.sha256()
    for name in sorted(members):
        if name != METADATA_MEMBER:
            digest.update(f"{name}\n{hashlib.sha256(members[name]).hexdigest()}\n".encode())
    rest = {k: v for k, v in metadata.items() if k != "checksum"}
    digest.update(json.dumps(rest, sort_keys=True, separators=(",", ":")).encode())
    return "sha256:" + digest.hexdigest()


def members_of(data: bytes) -> dict[str, bytes]:
    with zipfile.ZipFile(io.BytesIO(data)) as archive:
        return {name: archive.read(name) for name in archive.namelist()}


def with_metadata(original: bytes, resign: bool = True, **changed: object) -> bytes:
    """The model file with metadata fields changed, its checksum recomputed if
    ``resign``."""
    members = members_of(original)
    metadata = json.loads(members[METADATA_MEMBER]) | changed
    if resign:
        metadata["checksum"] = hand_checksum(members, metadata)
    return rezipped(original, METADATA_MEMBER, json.dumps(metadata).encode())


#: the synthetic dataset of the model-file tests: small enough to fit in seconds
SMALL = {"participants": 1, "blocks": 2, "block_rows": 60}


def small_ridge_file(folder: Path) -> bytes:
    """The bytes of a ridge model file fitted on a small synthetic task (a few seconds)."""
    import exogen

    config = exogen.build_config(
        {"dataset": {"name": "synthetic", "params": SMALL}, "selection": {"kind": "all"}}
    )
    model = exogen.fit_model("ridge", participant=1, tasks=["H"], config=config)
    return Path(model.save(folder / "m.skops")).read_bytes()
