"""The constants the tool shares with the viewer and the shaders, read from the repository's
schemas/constants.json (the one source; a unit test fails when a copy drifts from it).

Installed from its checkout (`pip install -e tools`), the package finds the file beside it.
"""

import json
from pathlib import Path

# tools/spmm/constants.py -> the repository root
CONSTANTS_PATH = Path(__file__).resolve().parents[2] / "schemas" / "constants.json"


def _load():
    try:
        return json.loads(CONSTANTS_PATH.read_text("utf-8"))
    except OSError as e:
        raise RuntimeError(
            f"{CONSTANTS_PATH}: cannot read the shared constants ({e.strerror}); install the tool "
            "with `pip install -e tools` from the repository"
        ) from None


CONSTANTS = _load()

MANIFEST_VERSION = CONSTANTS["manifestVersion"]
DIRECTIONS_VERSION = CONSTANTS["directionsVersion"]
# Lobe family names in id order: a family's index is its id in the lobe table and the shaders.
FAMILY_ORDER = tuple(f["name"] for f in CONSTANTS["lobeFamilies"])
# name -> ((parameter name, lower, upper), ...), in the order the lobe table stores them.
FAMILY_PARAMETERS = {
    f["name"]: tuple((p["name"], p["min"], p["max"]) for p in f["parameters"])
    for f in CONSTANTS["lobeFamilies"]
}
FAMILY_ANISOTROPIC = {f["name"]: f["anisotropic"] for f in CONSTANTS["lobeFamilies"]}
TABLE_WIDTH = CONSTANTS["lobeTable"]["width"]  # texels per row of the lobe table
TEXELS_PER_LOBE = CONSTANTS["lobeTable"]["texelsPerLobe"]
LOBES_PER_ROW = TABLE_WIDTH // TEXELS_PER_LOBE
MAX_TABLE_LOBES = CONSTANTS["lobeTable"]["maxLobes"]  # table indices are 2 bytes
MAX_LOBES_PER_TEXEL = CONSTANTS["maxLobesPerTexel"]
MAX_LIGHTS = CONSTANTS["maxLights"]
CANVAS_MIN_SIZE = CONSTANTS["canvas"]["minSize"]
CANVAS_MAX_SIZE = CONSTANTS["canvas"]["maxSize"]
# Compressed data (zip members, .npz fields, zstd KTX2 levels) may decode to at most maxRatio times
# its stored size once it decodes to more than floorBytes (small tables may be all zeros).
MAX_EXPANSION = CONSTANTS["expansion"]["maxRatio"]
EXPANSION_FLOOR = CONSTANTS["expansion"]["floorBytes"]
MAX_LEVELS = CONSTANTS["maxLevels"]  # levels of the prefiltered pyramid at most (issue 13)
