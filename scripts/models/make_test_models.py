#!/usr/bin/env python3
"""Generates small ONNX models with exactly the Grounding DINO and EdgeSAM signatures
that lac-edge's `onnx-grounded` backend expects, a BERT-style WordPiece tokenizer.json
and the model manifest, so the Rust pipeline can be tested without the real weights.

The models compute something simple and inspectable:
- detector: the image is pooled to a G x G grid (one query per cell); a token's logit
  for a query is high when the cell's colour is near the colour the token names
  ("red", "blue", "green"), adjusted slightly by the position ids, token types, the
  attention mask and the text self-attention mask; a query's box is its cell, a little wider.
- encoder: 16 x 16 average pooling then a fixed 1 x 1 convolution to 256 channels.
- scene.png: a 640 x 480 frame with a red box at x 100..299, y 120..279 and a blue box
  at x 380..559, y 200..399 (inclusive pixel ranges).
- decoder: four masks per prompt, each the signed distance to the prompted box (from
  the points labelled 2 and 3) with a different margin, plus a term from the
  embeddings; scores from the box size and the embeddings.

Usage: make_test_models.py OUT_DIR
"""

import json
import sys
from pathlib import Path

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

IR_VERSION = 10
OPSET = 17
GRID = 15
MAX_TEXT_LEN = 256
EMBED_DIM = 256

VOCAB = [
    "[PAD]", "[UNK]", "[CLS]", "[SEP]", "[MASK]", ".", "?", ",",
    "red", "blue", "green", "box", "door", "closed", "chair", "with", "a", "seated",
    "person", "sign", "wet", "floor", "##s", "##ed", "the", "open", "table",
]
# Normalised colours (ImageNet mean/std) the colour words stand for.
MEAN = np.array([0.485, 0.456, 0.406])
STD = np.array([0.229, 0.224, 0.225])
COLOURS = {"red": (220, 30, 30), "blue": (30, 40, 220), "green": (30, 200, 40)}


def norm_colour(rgb):
    return (np.array(rgb) / 255.0 - MEAN) / STD


def const(name, array):
    return numpy_helper.from_array(np.asarray(array), name)


def make_model(graph, path):
    model = helper.make_model(
        graph, opset_imports=[helper.make_opsetid("", OPSET)], producer_name="lac-test-models"
    )
    model.ir_version = IR_VERSION
    onnx.checker.check_model(model)
    onnx.save(model, path)


def grounding_dino(path):
    rng = np.random.default_rng(7)
    vocab_size = len(VOCAB)
    # Token embedding: 3 colour dims + 1 strength dim.
    tok = np.zeros((vocab_size, 4), np.float32)
    for word, rgb in COLOURS.items():
        tok[VOCAB.index(word), :3] = norm_colour(rgb)
        tok[VOCAB.index(word), 3] = 1.0
    pos = (rng.standard_normal((MAX_TEXT_LEN, 4)) * 0.05).astype(np.float32)
    typ = (rng.standard_normal((2, 4)) * 0.05).astype(np.float32)
    cells = []
    for i in range(GRID):
        for j in range(GRID):
            cells.append([(j + 0.5) / GRID, (i + 0.5) / GRID, 1.1 / GRID, 1.1 / GRID])
    base_boxes = np.array(cells, np.float32)[None]
    box_weights = (rng.standard_normal((3, 4)) * 0.5).astype(np.float32)
    nodes = [
        # Image features: one query per grid cell, [1, Q, 3].
        helper.make_node("Constant", [], ["roi_empty"], value=const("roi_v", np.zeros(0, np.float32))),
        helper.make_node("Constant", [], ["scales_empty"], value=const("sc_v", np.zeros(0, np.float32))),
        helper.make_node("Constant", [], ["pool_sizes"], value=const("ps_v", np.array([1, 3, GRID, GRID], np.int64))),
        helper.make_node("Resize", ["img", "roi_empty", "scales_empty", "pool_sizes"], ["pooled"],
                         mode="linear", coordinate_transformation_mode="half_pixel"),
        helper.make_node("Constant", [], ["flat_shape"], value=const("fs_v", np.array([1, 3, GRID * GRID], np.int64))),
        helper.make_node("Reshape", ["pooled", "flat_shape"], ["flat"]),
        helper.make_node("Transpose", ["flat"], ["feat"], perm=[0, 2, 1]),
        # Text features [1, T, 4].
        helper.make_node("Constant", [], ["tok_table"], value=const("tok_v", tok)),
        helper.make_node("Constant", [], ["pos_table"], value=const("pos_v", pos)),
        helper.make_node("Constant", [], ["typ_table"], value=const("typ_v", typ)),
        helper.make_node("Gather", ["tok_table", "input_ids"], ["tok_emb"], axis=0),
        helper.make_node("Gather", ["pos_table", "position_ids"], ["pos_emb"], axis=0),
        helper.make_node("Gather", ["typ_table", "token_type_ids"], ["typ_emb"], axis=0),
        helper.make_node("Add", ["tok_emb", "pos_emb"], ["emb_a"]),
        helper.make_node("Add", ["emb_a", "typ_emb"], ["emb"]),
        # Phrase mixing with the text self-attention mask.
        helper.make_node("Cast", ["text_token_mask"], ["mask_f"], to=TensorProto.FLOAT),
        helper.make_node("MatMul", ["mask_f", "emb"], ["mixed_sum"]),
        helper.make_node("ReduceSum", ["mask_f", "axes_last"], ["mask_rows"], keepdims=1),
        helper.make_node("Constant", [], ["axes_last"], value=const("al_v", np.array([-1], np.int64))),
        helper.make_node("Constant", [], ["one"], value=const("one_v", np.array(1.0, np.float32))),
        helper.make_node("Max", ["mask_rows", "one"], ["mask_rows_safe"]),
        helper.make_node("Div", ["mixed_sum", "mask_rows_safe"], ["mixed"]),
        helper.make_node("Constant", [], ["mix_w"], value=const("mw_v", np.array(0.05, np.float32))),
        helper.make_node("Mul", ["mixed", "mix_w"], ["mixed_w"]),
        helper.make_node("Add", ["emb", "mixed_w"], ["text_raw"]),
        helper.make_node("Cast", ["attention_mask"], ["attn_f"], to=TensorProto.FLOAT),
        helper.make_node("Unsqueeze", ["attn_f", "axes_last"], ["attn_col"]),
        helper.make_node("Mul", ["text_raw", "attn_col"], ["text"]),
        # Split colour (3) and strength (1).
        helper.make_node("Constant", [], ["split_sizes"], value=const("ss_v", np.array([3, 1], np.int64))),
        helper.make_node("Split", ["text", "split_sizes"], ["text_c", "text_s"], axis=2),
        # Squared distance |f - c|^2 = |f|^2 - 2 f.c + |c|^2 -> [1, Q, T].
        helper.make_node("Transpose", ["text_c"], ["text_c_t"], perm=[0, 2, 1]),
        helper.make_node("MatMul", ["feat", "text_c_t"], ["fc"]),
        helper.make_node("Mul", ["feat", "feat"], ["ff_e"]),
        helper.make_node("ReduceSum", ["ff_e", "axes_last"], ["ff"], keepdims=1),
        helper.make_node("Mul", ["text_c", "text_c"], ["cc_e"]),
        helper.make_node("ReduceSum", ["cc_e", "axes_last"], ["cc"], keepdims=1),
        helper.make_node("Transpose", ["cc"], ["cc_t"], perm=[0, 2, 1]),
        helper.make_node("Constant", [], ["two"], value=const("two_v", np.array(2.0, np.float32))),
        helper.make_node("Mul", ["fc", "two"], ["fc2"]),
        helper.make_node("Sub", ["ff", "fc2"], ["d_a"]),
        helper.make_node("Add", ["d_a", "cc_t"], ["dist2"]),
        # logit = s * (4 - 2 * d^2) - (1 - s) * 6
        helper.make_node("Transpose", ["text_s"], ["s_t"], perm=[0, 2, 1]),
        helper.make_node("Constant", [], ["four"], value=const("four_v", np.array(4.0, np.float32))),
        helper.make_node("Mul", ["dist2", "two"], ["d2x2"]),
        helper.make_node("Sub", ["four", "d2x2"], ["close"]),
        helper.make_node("Mul", ["close", "s_t"], ["pos_part"]),
        helper.make_node("Sub", ["one", "s_t"], ["not_s"]),
        helper.make_node("Constant", [], ["six"], value=const("six_v", np.array(6.0, np.float32))),
        helper.make_node("Mul", ["not_s", "six"], ["neg_part"]),
        helper.make_node("Sub", ["pos_part", "neg_part"], ["logits_t"]),
        # Pad the token axis to MAX_TEXT_LEN with -inf.
        helper.make_node("Shape", ["input_ids"], ["ids_shape"]),
        helper.make_node("Constant", [], ["idx1"], value=const("i1_v", np.array([1], np.int64))),
        helper.make_node("Gather", ["ids_shape", "idx1"], ["seq_len"], axis=0),
        helper.make_node("Constant", [], ["max_len"], value=const("ml_v", np.array([MAX_TEXT_LEN], np.int64))),
        helper.make_node("Sub", ["max_len", "seq_len"], ["pad_len"]),
        helper.make_node("Constant", [], ["zeros5"], value=const("z5_v", np.zeros(5, np.int64))),
        helper.make_node("Concat", ["zeros5", "pad_len"], ["pads"], axis=0),
        helper.make_node("Constant", [], ["neg_inf"], value=const("ni_v", np.array(-np.inf, np.float32))),
        helper.make_node("Pad", ["logits_t", "pads", "neg_inf"], ["logits"], mode="constant"),
        # Boxes: the cell, a little wider, moved slightly by an image term.
        helper.make_node("Constant", [], ["box_w"], value=const("bw_v", box_weights)),
        helper.make_node("MatMul", ["feat", "box_w"], ["box_f"]),
        helper.make_node("Tanh", ["box_f"], ["box_t"]),
        helper.make_node("Constant", [], ["box_scale"], value=const("bs_v", np.array(0.004, np.float32))),
        helper.make_node("Mul", ["box_t", "box_scale"], ["box_delta"]),
        helper.make_node("Constant", [], ["base_boxes"], value=const("bb_v", base_boxes)),
        helper.make_node("Add", ["base_boxes", "box_delta"], ["boxes"]),
    ]
    # Move the late constant before its first use.
    nodes.insert(0, nodes.pop(next(i for i, n in enumerate(nodes) if n.output[0] == "axes_last")))
    graph = helper.make_graph(
        nodes,
        "grounding_dino_test",
        [
            helper.make_tensor_value_info("img", TensorProto.FLOAT, [1, 3, "height", "width"]),
            helper.make_tensor_value_info("input_ids", TensorProto.INT64, [1, "seq_len"]),
            helper.make_tensor_value_info("attention_mask", TensorProto.BOOL, [1, "seq_len"]),
            helper.make_tensor_value_info("position_ids", TensorProto.INT64, [1, "seq_len"]),
            helper.make_tensor_value_info("token_type_ids", TensorProto.INT64, [1, "seq_len"]),
            helper.make_tensor_value_info("text_token_mask", TensorProto.BOOL, [1, "seq_len", "seq_len"]),
        ],
        [
            helper.make_tensor_value_info("logits", TensorProto.FLOAT, [1, GRID * GRID, MAX_TEXT_LEN]),
            helper.make_tensor_value_info("boxes", TensorProto.FLOAT, [1, GRID * GRID, 4]),
        ],
    )
    make_model(graph, path)


def edge_sam_encoder(path):
    rng = np.random.default_rng(11)
    weight = (rng.standard_normal((EMBED_DIM, 3, 1, 1)) * 0.5).astype(np.float32)
    weight[0, :, 0, 0] = [1.0, 0.0, 0.0]  # channel 0 = pooled red
    bias = (rng.standard_normal(EMBED_DIM) * 0.1).astype(np.float32)
    bias[0] = 0.0
    nodes = [
        helper.make_node("AveragePool", ["image"], ["pooled"], kernel_shape=[16, 16], strides=[16, 16]),
        helper.make_node("Constant", [], ["w"], value=const("w_v", weight)),
        helper.make_node("Constant", [], ["b"], value=const("b_v", bias)),
        helper.make_node("Conv", ["pooled", "w", "b"], ["image_embeddings"]),
    ]
    graph = helper.make_graph(
        nodes,
        "edge_sam_encoder_test",
        [helper.make_tensor_value_info("image", TensorProto.FLOAT, [1, 3, 1024, 1024])],
        [helper.make_tensor_value_info("image_embeddings", TensorProto.FLOAT, [1, EMBED_DIM, 64, 64])],
    )
    make_model(graph, path)


def edge_sam_decoder(path):
    grid = ((np.arange(256, dtype=np.float32) + 0.5) * 4.0)
    gx = grid.reshape(1, 1, 1, 256)
    gy = grid.reshape(1, 1, 256, 1)
    margins = np.array([0.0, 6.0, -8.0, 12.0], np.float32).reshape(1, 4, 1, 1)
    alphas = np.array([0.5, 1.0, 0.25, 0.0], np.float32).reshape(1, 4, 1, 1)
    betas = np.array([0.2, -0.1, 0.3, 0.1], np.float32).reshape(1, 4)
    gammas = np.array([0.5, 0.2, 1.5, -0.5], np.float32).reshape(1, 4)
    nodes = [
        helper.make_node("Constant", [], ["two"], value=const("two_v", np.array(2.0, np.float32))),
        helper.make_node("Constant", [], ["three"], value=const("three_v", np.array(3.0, np.float32))),
        helper.make_node("Constant", [], ["one"], value=const("one_v", np.array(1.0, np.float32))),
        helper.make_node("Constant", [], ["ax1"], value=const("ax1_v", np.array([1], np.int64))),
        helper.make_node("Equal", ["point_labels", "two"], ["is_tl_b"]),
        helper.make_node("Equal", ["point_labels", "three"], ["is_br_b"]),
        helper.make_node("Cast", ["is_tl_b"], ["is_tl"], to=TensorProto.FLOAT),
        helper.make_node("Cast", ["is_br_b"], ["is_br"], to=TensorProto.FLOAT),
        helper.make_node("Unsqueeze", ["is_tl", "ax_last"], ["is_tl_c"]),
        helper.make_node("Unsqueeze", ["is_br", "ax_last"], ["is_br_c"]),
        helper.make_node("Constant", [], ["ax_last"], value=const("axl_v", np.array([-1], np.int64))),
        helper.make_node("Mul", ["point_coords", "is_tl_c"], ["tl_w"]),
        helper.make_node("Mul", ["point_coords", "is_br_c"], ["br_w"]),
        helper.make_node("ReduceSum", ["tl_w", "ax1"], ["tl_sum"], keepdims=0),
        helper.make_node("ReduceSum", ["br_w", "ax1"], ["br_sum"], keepdims=0),
        helper.make_node("ReduceSum", ["is_tl_c", "ax1"], ["tl_n"], keepdims=0),
        helper.make_node("ReduceSum", ["is_br_c", "ax1"], ["br_n"], keepdims=0),
        helper.make_node("Max", ["tl_n", "one"], ["tl_n1"]),
        helper.make_node("Max", ["br_n", "one"], ["br_n1"]),
        helper.make_node("Div", ["tl_sum", "tl_n1"], ["tl"]),  # [1, 2]
        helper.make_node("Div", ["br_sum", "br_n1"], ["br"]),
        helper.make_node("Constant", [], ["split2"], value=const("s2_v", np.array([1, 1], np.int64))),
        helper.make_node("Split", ["tl", "split2"], ["x0", "y0"], axis=1),  # [1, 1] each
        helper.make_node("Split", ["br", "split2"], ["x1", "y1"], axis=1),
        helper.make_node("Constant", [], ["shape4"], value=const("sh4_v", np.array([1, 1, 1, 1], np.int64))),
        helper.make_node("Reshape", ["x0", "shape4"], ["x0r"]),
        helper.make_node("Reshape", ["y0", "shape4"], ["y0r"]),
        helper.make_node("Reshape", ["x1", "shape4"], ["x1r"]),
        helper.make_node("Reshape", ["y1", "shape4"], ["y1r"]),
        helper.make_node("Constant", [], ["gx"], value=const("gx_v", gx)),
        helper.make_node("Constant", [], ["gy"], value=const("gy_v", gy)),
        helper.make_node("Sub", ["gx", "x0r"], ["dl"]),
        helper.make_node("Sub", ["x1r", "gx"], ["dr"]),
        helper.make_node("Sub", ["gy", "y0r"], ["dt"]),
        helper.make_node("Sub", ["y1r", "gy"], ["db"]),
        helper.make_node("Min", ["dl", "dr"], ["dx"]),
        helper.make_node("Min", ["dt", "db"], ["dy"]),
        helper.make_node("Min", ["dx", "dy"], ["dist"]),  # [1, 1, 256, 256]
        # Embedding term: channel 0 upsampled to 256 x 256.
        helper.make_node("Constant", [], ["starts"], value=const("st_v", np.array([0], np.int64))),
        helper.make_node("Constant", [], ["ends"], value=const("en_v", np.array([1], np.int64))),
        helper.make_node("Slice", ["image_embeddings", "starts", "ends", "ax1"], ["ch0"]),
        helper.make_node("Constant", [], ["roi_empty"], value=const("roi_v", np.zeros(0, np.float32))),
        helper.make_node("Constant", [], ["up_scales"], value=const("us_v", np.array([1, 1, 4, 4], np.float32))),
        helper.make_node("Resize", ["ch0", "roi_empty", "up_scales"], ["ch0_up"], mode="linear",
                         coordinate_transformation_mode="half_pixel"),
        helper.make_node("Constant", [], ["margins"], value=const("m_v", margins)),
        helper.make_node("Constant", [], ["alphas"], value=const("a_v", alphas)),
        helper.make_node("Sub", ["dist", "margins"], ["dm"]),  # [1, 4, 256, 256]
        helper.make_node("Mul", ["ch0_up", "alphas"], ["emb_term"]),
        helper.make_node("Add", ["dm", "emb_term"], ["masks"]),
        # Scores from the embeddings' mean and the box width.
        helper.make_node("ReduceMean", ["ch0"], ["ch0_mean"], keepdims=0),
        helper.make_node("Sub", ["x1", "x0"], ["bw"]),  # [1, 1]
        helper.make_node("Constant", [], ["inv1024"], value=const("iv_v", np.array(1.0 / 1024.0, np.float32))),
        helper.make_node("Mul", ["bw", "inv1024"], ["bw_n"]),
        helper.make_node("Constant", [], ["betas"], value=const("be_v", betas)),
        helper.make_node("Constant", [], ["gammas"], value=const("ga_v", gammas)),
        helper.make_node("Mul", ["betas", "ch0_mean"], ["s_a"]),
        helper.make_node("Mul", ["gammas", "bw_n"], ["s_b"]),
        helper.make_node("Add", ["s_a", "s_b"], ["s_sum"]),
        helper.make_node("Sigmoid", ["s_sum"], ["scores"]),
    ]
    # Move the late constant before its first use.
    nodes.insert(0, nodes.pop(next(i for i, n in enumerate(nodes) if n.output[0] == "ax_last")))
    graph = helper.make_graph(
        nodes,
        "edge_sam_decoder_test",
        [
            helper.make_tensor_value_info("image_embeddings", TensorProto.FLOAT, [1, EMBED_DIM, 64, 64]),
            helper.make_tensor_value_info("point_coords", TensorProto.FLOAT, [1, "num_points", 2]),
            helper.make_tensor_value_info("point_labels", TensorProto.FLOAT, [1, "num_points"]),
        ],
        [
            helper.make_tensor_value_info("scores", TensorProto.FLOAT, [1, 4]),
            helper.make_tensor_value_info("masks", TensorProto.FLOAT, [1, 4, 256, 256]),
        ],
    )
    make_model(graph, path)


def tokenizer_json(path):
    """A BERT uncased WordPiece tokenizer.json (the layout `tokenizers` writes for BERT)."""
    from tokenizers import Tokenizer, decoders, normalizers, pre_tokenizers, processors
    from tokenizers.models import WordPiece

    vocab = {token: i for i, token in enumerate(VOCAB)}
    tok = Tokenizer(WordPiece(vocab, unk_token="[UNK]", max_input_chars_per_word=100))
    tok.normalizer = normalizers.BertNormalizer(
        clean_text=True, handle_chinese_chars=True, strip_accents=None, lowercase=True
    )
    tok.pre_tokenizer = pre_tokenizers.BertPreTokenizer()
    tok.post_processor = processors.TemplateProcessing(
        single="[CLS] $A [SEP]",
        pair="[CLS] $A [SEP] $B:1 [SEP]:1",
        special_tokens=[("[CLS]", vocab["[CLS]"]), ("[SEP]", vocab["[SEP]"])],
    )
    tok.decoder = decoders.WordPiece(prefix="##")
    tok.save(str(path))


MANIFEST = """# Model manifest for lac-edge's onnx-grounded backend (generated test models).
[grounding_dino]
model = "grounding_dino.onnx"
tokenizer = "tokenizer.json"
max_text_len = 256
shorter_side = 800
max_side = 1333

[edge_sam]
encoder = "edge_sam_encoder.onnx"
decoder = "edge_sam_decoder.onnx"
image_size = 1024
"""


def scene(path):
    """640 x 480 test frame: grey floor, a red box and a blue box at known places."""
    from PIL import Image, ImageDraw

    img = Image.new("RGB", (640, 480), (128, 128, 120))
    draw = ImageDraw.Draw(img)
    draw.rectangle([100, 120, 299, 279], fill=COLOURS["red"])
    draw.rectangle([380, 200, 559, 399], fill=COLOURS["blue"])
    img.save(path)


def main():
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "target/lac-test-models/grounded")
    out.mkdir(parents=True, exist_ok=True)
    grounding_dino(out / "grounding_dino.onnx")
    edge_sam_encoder(out / "edge_sam_encoder.onnx")
    edge_sam_decoder(out / "edge_sam_decoder.onnx")
    tokenizer_json(out / "tokenizer.json")
    (out / "models.toml").write_text(MANIFEST)
    scene(out / "scene.png")
    print(json.dumps({"dir": str(out), "files": sorted(p.name for p in out.iterdir())}))


if __name__ == "__main__":
    main()
