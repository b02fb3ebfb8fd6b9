#!/usr/bin/env bash
# Creates the project's Python virtual environment with the pinned wheels (idempotent).
set -euo pipefail
source "$(dirname "$0")/env.sh"
if [ ! -x "$LAC_VENV/bin/python" ]; then
  python3 -m venv "$LAC_VENV"
fi
want="onnxruntime==$LAC_ONNXRUNTIME_VERSION onnx==$LAC_ONNX_VERSION rapidocr-onnxruntime==$LAC_RAPIDOCR_VERSION tokenizers==$LAC_TOKENIZERS_VERSION eclipse-zenoh==$LAC_ZENOH_PY_VERSION rosbags==$LAC_ROSBAGS_VERSION mcap==$LAC_MCAP_PY_VERSION numpy"
if ! "$LAC_VENV/bin/python" - <<PY 2>/dev/null
import importlib.metadata as m
assert m.version("onnxruntime") == "$LAC_ONNXRUNTIME_VERSION"
assert m.version("onnx") == "$LAC_ONNX_VERSION"
assert m.version("rapidocr-onnxruntime") == "$LAC_RAPIDOCR_VERSION"
assert m.version("tokenizers") == "$LAC_TOKENIZERS_VERSION"
assert m.version("eclipse-zenoh") == "$LAC_ZENOH_PY_VERSION"
assert m.version("rosbags") == "$LAC_ROSBAGS_VERSION"
assert m.version("mcap") == "$LAC_MCAP_PY_VERSION"
PY
then
  "$LAC_VENV/bin/pip" install --quiet --disable-pip-version-check $want
fi
"$LAC_VENV/bin/python" -c "import onnxruntime, onnx; print('onnxruntime', onnxruntime.__version__, 'onnx', onnx.__version__)"
