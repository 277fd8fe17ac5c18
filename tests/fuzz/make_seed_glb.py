#!/usr/bin/env python3
"""Writes the fuzz_gltf seeds: tiny, valid glTF 2.0 binaries made from scratch (no asset files).

  corpus/fuzz_gltf/triangle.glb  one triangle: POSITION, NORMAL, TEXCOORD_0, uint16 indices
  corpus/fuzz_gltf/quad_tree.glb two triangles in a child node with TRS, uint8 indices, strided

  python3 make_seed_glb.py [OUT_DIR]   (default: corpus/fuzz_gltf beside this script)

.ci/fuzz writes them into build-fuzz/seeds/fuzz_gltf: no model file is committed.
"""
import sys
import json
import struct
from pathlib import Path


def glb(doc, binary):
    while len(binary) % 4:
        binary += b"\0"
    doc["buffers"] = [{"byteLength": len(binary)}]
    text = json.dumps(doc, separators=(",", ":")).encode()
    while len(text) % 4:
        text += b" "
    chunks = struct.pack("<II", len(text), 0x4E4F534A) + text
    chunks += struct.pack("<II", len(binary), 0x004E4942) + binary
    return struct.pack("<III", 0x46546C67, 2, 12 + len(chunks)) + chunks


def triangle():
    pos = struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)
    nrm = struct.pack("<9f", 0, 0, 1, 0, 0, 1, 0, 0, 1)
    uv = struct.pack("<6f", 0, 0, 1, 0, 0, 1)
    idx = struct.pack("<3H", 0, 1, 2) + b"\0\0"
    views, off = [], 0
    for part in (pos, nrm, uv, idx):
        views.append({"buffer": 0, "byteOffset": off, "byteLength": len(part)})
        off += len(part)
    views[3]["byteLength"] = 6
    doc = {
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2},
                                    "indices": 3}]}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
             "min": [0, 0, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5126, "count": 3, "type": "VEC2"},
            {"bufferView": 3, "componentType": 5123, "count": 3, "type": "SCALAR"},
        ],
        "bufferViews": views,
    }
    return glb(doc, pos + nrm + uv + idx)


def quad_tree():
    # Interleaved position + normal + uv (32-byte stride), four vertices.
    verts = [(0, 0, 0, 0, 0, 1, 0, 0), (1, 0, 0, 0, 0, 1, 1, 0),
             (1, 1, 0, 0, 0, 1, 1, 1), (0, 1, 0, 0, 0, 1, 0, 1)]
    inter = b"".join(struct.pack("<8f", *v) for v in verts)
    idx = bytes([0, 1, 2, 0, 2, 3]) + b"\0\0"
    doc = {
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"children": [1], "translation": [0, 0.1, 0]},
                  {"mesh": 0, "scale": [1, 1, -1], "rotation": [0, 0.7071068, 0, 0.7071068]}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2},
                                    "indices": 3, "mode": 4}]}],
        "accessors": [
            {"bufferView": 0, "byteOffset": 0, "componentType": 5126, "count": 4, "type": "VEC3",
             "min": [0, 0, 0], "max": [1, 1, 0]},
            {"bufferView": 0, "byteOffset": 12, "componentType": 5126, "count": 4, "type": "VEC3"},
            {"bufferView": 0, "byteOffset": 24, "componentType": 5126, "count": 4, "type": "VEC2"},
            {"bufferView": 1, "componentType": 5121, "count": 6, "type": "SCALAR"},
        ],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": len(inter), "byteStride": 32},
            {"buffer": 0, "byteOffset": len(inter), "byteLength": 6},
        ],
    }
    return glb(doc, inter + idx)


if __name__ == "__main__":
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).resolve().parent / "corpus" / "fuzz_gltf"
    out.mkdir(parents=True, exist_ok=True)
    (out / "triangle.glb").write_bytes(triangle())
    (out / "quad_tree.glb").write_bytes(quad_tree())
