"""The model file: a fitted estimator written with skops, and its metadata beside it.

A model file is the zip archive ``skops.io`` writes (never a plain pickle) with one more
member, ``exogen-model.json``: the metadata (format, format version, what the model reads
and predicts: its recipe; how and on what it was trained: its record;
``exogen.experiments.model_metadata`` checks both, and the estimator against them). The
metadata is read without building any object, so that ``exogen models show`` and the
format-version check never load the estimator. Loading the estimator first lists the
types the file would build (``skops.io.get_untrusted_types``) and refuses the file if any
of them is not in ``TRUSTED_TYPES``, a fixed list of the types exogen's registered models
are made of: a file edited to build anything else (``os.system``, a class of another
package) is refused before any of it is built.

The metadata also carries ``checksum``: the sha256 of every other member's name and
content and of the metadata itself (canonical JSON, without the checksum), verified
before anything else is read from the file, so that a payload or a metadata field edited
since ``exogen fit`` wrote it is refused, where a payload edited into another valid model
would otherwise predict. It proves integrity (no accidental or hand edit), not who wrote
the file: whoever edits it can compute a new checksum.
"""

from __future__ import annotations

import hashlib
import io
import json
import zipfile
import zlib
from pathlib import Path
from typing import Any

from exogen.atomic import write_atomic
from exogen.errors import DataError, not_a_file
from exogen.experiments.model_metadata import check_estimator, check_metadata

#: what the ``format`` entry of every exogen model file says
FORMAT = "exogen-model"
#: the layout of the metadata and estimator; a file of another version is refused
#: (2: LWPR keeps every float of a field in one row of ``Fields.buf``)
FORMAT_VERSION = 2
#: the archive member that holds the metadata
METADATA_MEMBER = "exogen-model.json"
#: the metadata field that holds ``"sha256:" + content_checksum(...)``
CHECKSUM_FIELD = "checksum"
#: the archive member of a calibrated model that holds its OOD reference (a skops file
#: of its own: the training inputs' scaler and nearest-neighbour index)
OOD_MEMBER = "exogen-ood.skops"
#: the archive member of a model whose widths follow a learned difficulty: its boosters
#: (``exogen.evaluation.cross_task.Difficulty.to_plain``)
DIFFICULTY_MEMBER = "exogen-difficulty.skops"
#: the members a calibrated model may hold beside its estimator, in ``write_model_file``'s
#: ``trust`` order
TRUST_MEMBERS = (OOD_MEMBER, DIFFICULTY_MEMBER)
#: every type the registered models' fitted pipelines (and a calibration's OOD reference
#: and learned difficulty) are made of, beyond those skops trusts itself (numpy arrays,
#: builtins, scikit-learn's estimators)
TRUSTED_TYPES: frozenset[str] = frozenset(
    {
        "exogen.models.gpr.GaussianProcess",
        "exogen.models.inducing.InducingKernelFeatures",
        "exogen.models.knn.WeightedKNNRegressor",
        "exogen.models.lwpr.LWPR",
        "exogen.models.lwpr_kernels.Fields",
        "exogen.models.lwpr_kernels.Params",
        "exogen.models.references.SameStepRegressor",
        "exogen.models.references.ZeroDeltaRegressor",
        "exogen.models.residual.ResidualRegressor",
        "exogen.models.scalable.NystroemSVR",
        "exogen.models.scalable.SparseGPR",
        "exogen.models.scaling.GuardedStandardScaler",
        "exogen.models.svr.MultiOutputKernelSVR",
        "sklearn.gaussian_process.kernels.ConstantKernel",
        "sklearn.gaussian_process.kernels.Matern",
        "sklearn.gaussian_process.kernels.Sum",
        "sklearn.gaussian_process.kernels.WhiteKernel",
        # the trees of a learned difficulty's boosters (HistGradientBoostingRegressor)
        "sklearn.ensemble._hist_gradient_boosting.predictor.TreePredictor",
        "sklearn.metrics._dist_metrics.EuclideanDistance64",
        "sklearn.neighbors._ball_tree.BallTree",
        "sklearn.neighbors._kd_tree.KDTree",
        "xgboost.core.Booster",
        "xgboost.sklearn.XGBRegressor",
    }
)


#: what reading a member of a damaged archive raises: a bad header or CRC, a cut or
#: damaged deflate stream, an unknown compression method or an encrypted member
_ZIP_ERRORS = (
    zipfile.BadZipFile,
    zlib.error,
    EOFError,
    NotImplementedError,
    RuntimeError,
    ValueError,
    OSError,
)


def write_model_file(
    path: Path,
    estimator: Any,
    metadata: dict[str, Any],
    trust: tuple[Any | None, Any | None] = (None, None),
) -> None:
    """Write ``estimator``, ``metadata`` (JSON values) and, for a calibrated model, its
    OOD reference and learned difficulty (``trust``, each None if absent) to ``path``
    atomically."""
    import skops.io as sio

    header = {**metadata, "format": FORMAT, "format_version": FORMAT_VERSION}
    # deflated: an LWPR's receptive fields are mostly zeros (12.9 MB stored, 1.4 MB
    # deflated for 250 PeARL samples; docs/notebook.md, "Model files")
    buffer = io.BytesIO(sio.dumps(estimator, compression=zipfile.ZIP_DEFLATED))
    with zipfile.ZipFile(buffer, "a", compression=zipfile.ZIP_DEFLATED) as archive:
        for member, payload in zip(TRUST_MEMBERS, trust, strict=True):
            if payload is not None:
                archive.writestr(member, sio.dumps(payload))
        # over every member written before it, the OOD reference included
        header[CHECKSUM_FIELD] = "sha256:" + content_checksum(archive, header)
        archive.writestr(METADATA_MEMBER, json.dumps(header, indent=2))
    write_atomic(path, buffer.getvalue())


def read_metadata(path: Path) -> dict[str, Any]:
    """The metadata of the model file at ``path``, after checking that it is one, of the
    format version this exogen reads (a ``DataError`` naming the file otherwise)."""
    return _checked_metadata(path, _read_bytes(path))


def read_model_file(path: Path) -> tuple[Any, dict[str, Any]]:
    """The estimator and metadata of the model file at ``path``; a file that is not one,
    of another format version, or that would build an untrusted type is refused."""
    data = _read_bytes(path)
    metadata = _checked_metadata(path, data)
    estimator = _trusted_load(path, data)
    check_estimator(path, estimator, check_metadata(path, metadata), metadata)
    return estimator, metadata


def read_trust_members(path: Path) -> tuple[Any | None, Any | None]:
    """The OOD reference and the learned difficulty of a calibrated model file (each None
    for a file without it), built under the same trust check as the estimator."""
    data = _read_bytes(path)
    try:
        with zipfile.ZipFile(io.BytesIO(data)) as archive:
            names = set(archive.namelist())
            members = [archive.read(n) if n in names else None for n in TRUST_MEMBERS]
    except _ZIP_ERRORS as exc:
        raise DataError(f"damaged model file: {exc}", file=path) from None
    ood, difficulty = (None if m is None else _trusted_load(path, m) for m in members)
    return ood, difficulty


def _trusted_load(path: Path, data: bytes) -> Any:
    """The object of skops bytes ``data``, refused if it would build an untrusted type."""
    import skops.io as sio

    try:
        wanted = sio.get_untrusted_types(data=data)
    except Exception as exc:  # skops raises what its parser meets: all mean "damaged"
        raise DataError(f"damaged model file: {exc}", file=path) from None
    refused = sorted(set(wanted) - TRUSTED_TYPES)
    if refused:
        raise DataError(
            f"refused: the model file would build untrusted type(s) {', '.join(refused)} "
            "(exogen loads only the types its registered models are made of)",
            file=path,
        )
    try:
        return sio.loads(data, trusted=list(wanted))
    except Exception as exc:
        raise DataError(f"damaged model file: {exc}", file=path) from None


def is_model_file(path: Path) -> bool:
    """Whether ``path`` is an exogen model file, of any format version (what ``exogen
    fit`` may replace)."""
    try:
        with zipfile.ZipFile(path) as archive:
            metadata = json.loads(archive.read(METADATA_MEMBER))
    except (KeyError, *_ZIP_ERRORS):
        return False
    return isinstance(metadata, dict) and metadata.get("format") == FORMAT


def _read_bytes(path: Path) -> bytes:
    if not path.is_file():
        raise DataError(not_a_file(path, "model file"), file=path)
    data = path.read_bytes()
    if not zipfile.is_zipfile(io.BytesIO(data)):
        raise DataError("not an exogen model file (not a skops zip archive)", file=path)
    return data


def _checked_metadata(path: Path, data: bytes) -> dict[str, Any]:
    try:
        with zipfile.ZipFile(io.BytesIO(data)) as archive:
            metadata = json.loads(archive.read(METADATA_MEMBER))
    except KeyError:
        raise DataError(
            f"not an exogen model file (no {METADATA_MEMBER}: a skops file written "
            "without exogen?)",
            file=path,
        ) from None
    except _ZIP_ERRORS as exc:
        raise DataError(f"damaged model file: {exc}", file=path) from None
    if not isinstance(metadata, dict) or metadata.get("format") != FORMAT:
        raise DataError(f"not an exogen model file (its format is not {FORMAT!r})", file=path)
    version = metadata.get("format_version")
    if version != FORMAT_VERSION:
        raise DataError(
            f"model format version {version!r} (written by exogen "
            f"{metadata.get('exogen_version', 'unknown')}); this exogen reads version "
            f"{FORMAT_VERSION}: fit the model again with this exogen (`exogen fit`)",
            file=path,
        )
    _check_checksum(path, data, metadata)
    # the checksum is the file's, not the model's: a model loaded and saved again gets
    # the checksum of its new file
    del metadata[CHECKSUM_FIELD]
    check_metadata(path, metadata)
    return metadata


def content_checksum(archive: zipfile.ZipFile, metadata: dict[str, Any]) -> str:
    """The sha256 (hex) of every member but the metadata (name and content, in name
    order) and of the metadata without its checksum (JSON, sorted keys, no spaces)."""
    digest = hashlib.sha256()
    for name in sorted(archive.namelist()):
        if name != METADATA_MEMBER:
            digest.update(f"{name}\n{hashlib.sha256(archive.read(name)).hexdigest()}\n".encode())
    rest = {k: v for k, v in metadata.items() if k != CHECKSUM_FIELD}
    digest.update(json.dumps(rest, sort_keys=True, separators=(",", ":")).encode())
    return digest.hexdigest()


def _check_checksum(path: Path, data: bytes, metadata: dict[str, Any]) -> None:
    """Refuse a file whose members or metadata changed since it was written, and one
    without a checksum (which anyone could strip from an edited file)."""
    stored = metadata.get(CHECKSUM_FIELD)
    if not isinstance(stored, str):
        raise DataError(
            f"the model file has no {CHECKSUM_FIELD!r} of its content (written by exogen "
            f"{metadata.get('exogen_version', 'unknown')}, before model files carried "
            "one, or the field was removed): fit the model again (`exogen fit`)",
            file=path,
        )
    try:
        with zipfile.ZipFile(io.BytesIO(data)) as archive:
            found = "sha256:" + content_checksum(archive, metadata)
    except _ZIP_ERRORS as exc:
        raise DataError(f"damaged model file: {exc}", file=path) from None
    if found != stored:
        raise DataError(
            f"checksum mismatch: the content hashes to {found}, the metadata says "
            f"{stored}: the model or its metadata was edited or damaged after it was "
            "written; fit it again",
            file=path,
        )
