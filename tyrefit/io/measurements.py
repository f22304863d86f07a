"""The public names of the measurement layer, kept importable from their old home.

The type and its builder are in :mod:`tyrefit.io.measurement`, the plausibility checks
in :mod:`tyrefit.io.plausibility`, the table of formats and the dispatch in
:mod:`tyrefit.io.formats`; tyrefit itself imports from those.
"""

from __future__ import annotations

from tyrefit.io.formats import (
    FORMATS,
    WRITE_FORMATS,
    detect_format,
    read_measurements,
    sniff,
    write_measurements,
)
from tyrefit.io.measurement import (
    CONDITIONING_COLUMNS,
    EXTRA_PREFIXES,
    Measurement,
    SourceChannel,
    as_measurement,
    build_measurement,
    channel_unit,
    declared_frame,
    export_columns,
    extra_name,
    is_known_column,
    metadata_json,
    parquet_error,
    round_significant,
    sidecar_path,
    spread_repeated_stamps,
)
from tyrefit.io.plausibility import check_lateral_sign, check_plausibility

__all__ = [
    "CONDITIONING_COLUMNS",
    "EXTRA_PREFIXES",
    "FORMATS",
    "WRITE_FORMATS",
    "Measurement",
    "SourceChannel",
    "as_measurement",
    "build_measurement",
    "channel_unit",
    "check_lateral_sign",
    "check_plausibility",
    "declared_frame",
    "detect_format",
    "export_columns",
    "extra_name",
    "is_known_column",
    "metadata_json",
    "parquet_error",
    "read_measurements",
    "round_significant",
    "sidecar_path",
    "sniff",
    "spread_repeated_stamps",
    "write_measurements",
]
