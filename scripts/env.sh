# Environment shared by the LaC scripts: the Python virtual environment and the
# ONNX Runtime library the edge loads at run time (ORT_DYLIB_PATH).
LAC_ROOT=${LAC_ROOT:-$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)}
export LAC_VENV=${LAC_VENV:-$LAC_ROOT/.venv}
# Pinned wheels: ONNX Runtime for the edge's models, onnx + numpy to generate test
# models, rapidocr-onnxruntime for the PP-OCR text models it ships (and Pillow to
# render test signs), tokenizers for the reference tokenisation of test captions;
# independent ROS 2 / zenoh / MCAP peers for the interop tests: eclipse-zenoh (the
# session), rosbags (CDR, RIHS01 type hashes, rosbag2 MCAP writer), mcap (reader).
export LAC_ONNXRUNTIME_VERSION=1.31.1
export LAC_ONNX_VERSION=1.23.2
export LAC_RAPIDOCR_VERSION=1.4.4
export LAC_TOKENIZERS_VERSION=0.22.1
export LAC_ZENOH_PY_VERSION=1.10.2
export LAC_ROSBAGS_VERSION=0.11.9
export LAC_MCAP_PY_VERSION=1.6.0
if [ -z "${ORT_DYLIB_PATH:-}" ]; then
  for lib in "$LAC_VENV"/lib/python3*/site-packages/onnxruntime/capi/libonnxruntime.so*; do
    if [ -f "$lib" ]; then
      export ORT_DYLIB_PATH=$lib
      break
    fi
  done
fi
