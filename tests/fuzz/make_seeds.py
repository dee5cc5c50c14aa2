#!/usr/bin/env python3
"""Writes the fuzz seed corpora into OUTDIR/<target>/: small valid files of every reader's format
(and of its variants: ascii / binary, quads, colours, texture coordinates, data URIs, external
buffers), so the fuzzer starts from inputs that reach deep into each parser. Deterministic output.
Usage: make_seeds.py OUTDIR"""
import base64
import json
import os
import struct
import sys

CUBE_V = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)]
CUBE_Q = [(0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6), (3, 0, 4, 7)]
CUBE_T = [t for q in CUBE_Q for t in ((q[0], q[1], q[2]), (q[0], q[2], q[3]))]


def put(root, target, name, data):
    d = os.path.join(root, target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


def obj_seeds(root):
    v = "".join("v %g %g %g\n" % p for p in CUBE_V)
    put(root, "obj", "cube_quads.obj", v + "".join("f %d %d %d %d\n" % tuple(i + 1 for i in q) for q in CUBE_Q))
    put(root, "obj", "cube_tris.obj", "# cube\n" + v + "".join("f %d %d %d\n" % tuple(i + 1 for i in t) for t in CUBE_T))
    vc = "".join("v %g %g %g 0.5 0.25 1\n" % p for p in CUBE_V)
    put(root, "obj", "cube_colors.obj", vc + "".join("f %d %d %d\n" % tuple(i + 1 for i in t) for t in CUBE_T))
    vt = "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
    vn = "vn 0 0 1\n"
    f = "".join("f %d/%d/1 %d/%d/1 %d/%d/1 %d/%d/1\n" % (q[0] + 1, 1, q[1] + 1, 2, q[2] + 1, 3, q[3] + 1, 4) for q in CUBE_Q)
    put(root, "obj", "cube_uv.obj", "mtllib m.mtl\nusemtl a\n" + v + vt + vn + "g side\no thing\ns 1\n" + f)
    put(root, "obj", "negative.obj", v + "f -8 -7 -6\nf -1 -2 -3 -4\nf 1//1 2//1 3//1\n")
    put(root, "obj", "line_cont.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 \\\n 2 3\r\n")
    put(root, "obj", "ngon.obj", "".join("v %g %g 0\n" % (i, i * i % 7) for i in range(12)) +
        "f " + " ".join(str(i + 1) for i in range(12)) + "\nl 1 2\np 3\n")


def ply_header(fmt, nv, nf, color=False, extra=""):
    h = "ply\nformat %s 1.0\ncomment seed\nelement vertex %d\nproperty float x\nproperty float y\nproperty float z\n" % (fmt, nv)
    if color:
        h += "property uchar red\nproperty uchar green\nproperty uchar blue\n"
    h += extra
    h += "element face %d\nproperty list uchar int vertex_indices\nend_header\n" % nf
    return h


def ply_seeds(root):
    body = "".join("%g %g %g\n" % p for p in CUBE_V) + "".join("4 %d %d %d %d\n" % q for q in CUBE_Q)
    put(root, "ply", "ascii_quads.ply", ply_header("ascii", 8, 6) + body)
    body = "".join("%g %g %g 255 128 0\n" % p for p in CUBE_V) + "".join("3 %d %d %d\n" % t for t in CUBE_T)
    put(root, "ply", "ascii_color.ply", ply_header("ascii", 8, 12, True) + body)
    for fmt, e in (("binary_little_endian", "<"), ("binary_big_endian", ">")):
        b = b"".join(struct.pack(e + "fff", *p) for p in CUBE_V)
        b += b"".join(struct.pack(e + "Biii", 3, *t) for t in CUBE_T)
        put(root, "ply", fmt + ".ply", ply_header(fmt, 8, 12).encode() + b)
    b = b"".join(struct.pack("<fffBBB", *p, 10, 20, 30) for p in CUBE_V)
    b += b"".join(struct.pack("<Biiii", 4, *q) for q in CUBE_Q)
    put(root, "ply", "binary_color_quads.ply", ply_header("binary_little_endian", 8, 6, True).encode() + b)
    h = ("ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty double x\nproperty double y\n"
         "property double z\nproperty float nx\nelement face 1\nproperty list uint8 uint32 vertex_index\n"
         "element edge 1\nproperty int a\nproperty int b\nend_header\n")
    b = b"".join(struct.pack("<dddf", x, y, 0.0, 1.0) for x, y in ((0, 0), (1, 0), (0, 1)))
    b += struct.pack("<BIII", 3, 0, 1, 2) + struct.pack("<ii", 0, 1)
    put(root, "ply", "double_extra.ply", h.encode() + b)


def off_seeds(root):
    put(root, "off", "cube.off", "OFF\n8 6 12\n" + "".join("%g %g %g\n" % p for p in CUBE_V) +
        "".join("4 %d %d %d %d\n" % q for q in CUBE_Q))
    put(root, "off", "tris.off", "OFF\n# comment\n8 12 0\n" + "".join("%g %g %g\n" % p for p in CUBE_V) +
        "".join("3 %d %d %d\n" % t for t in CUBE_T))
    put(root, "off", "coff.off", "COFF\n8 12 0\n" + "".join("%g %g %g 255 0 0 255\n" % p for p in CUBE_V) +
        "".join("3 %d %d %d 1 2 3\n" % t for t in CUBE_T))
    put(root, "off", "oneline.off", "OFF 3 1 0 0 0 0 1 0 0 0 1 0 3 0 1 2")


def tri_normal(a, b, c):
    u = [b[i] - a[i] for i in range(3)]
    w = [c[i] - a[i] for i in range(3)]
    return (u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0])


def stl_seeds(root):
    s = "solid cube\n"
    for t in CUBE_T:
        s += " facet normal %g %g %g\n  outer loop\n" % tri_normal(*(CUBE_V[i] for i in t))
        s += "".join("   vertex %g %g %g\n" % CUBE_V[i] for i in t)
        s += "  endloop\n endfacet\n"
    put(root, "stl", "ascii.stl", s + "endsolid cube\n")
    b = b"binary seed".ljust(80, b" ") + struct.pack("<I", len(CUBE_T))
    for t in CUBE_T:
        b += struct.pack("<3f", *tri_normal(*(CUBE_V[i] for i in t)))
        b += b"".join(struct.pack("<3f", *CUBE_V[i]) for i in t) + struct.pack("<H", 0)
    put(root, "stl", "binary.stl", b)
    put(root, "stl", "binary_solid_header.stl", b"solid but binary".ljust(80, b" ") + b[80:])


def gltf_doc(buffer_uri, blen, with_uv=False, image_uri=None, short_indices=True):
    doc = {
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0, "translation": [0, 1, 0], "children": []}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "mode": 4}]}],
        "buffers": [{"byteLength": blen}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 96, "target": 34962},
            {"buffer": 0, "byteOffset": 96, "byteLength": 72 if short_indices else 144, "target": 34963},
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 8, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 1]},
            {"bufferView": 1, "componentType": 5123 if short_indices else 5125, "count": 36, "type": "SCALAR"},
        ],
    }
    if buffer_uri is not None:
        doc["buffers"][0]["uri"] = buffer_uri
    if with_uv:
        doc["bufferViews"].append({"buffer": 0, "byteOffset": 96 + (72 if short_indices else 144), "byteLength": 64})
        doc["accessors"].append({"bufferView": 2, "componentType": 5126, "count": 8, "type": "VEC2"})
        doc["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"] = 2
        doc["meshes"][0]["primitives"][0]["material"] = 0
        doc["materials"] = [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0},
                                                        "baseColorFactor": [1, 1, 1, 1]}}]
        doc["textures"] = [{"source": 0}]
        doc["images"] = [{"uri": image_uri}]
    return doc


def cube_buffer(short_indices=True, with_uv=False):
    b = b"".join(struct.pack("<3f", *p) for p in CUBE_V)
    b += b"".join(struct.pack("<H" if short_indices else "<I", i) for t in CUBE_T for i in t)
    if with_uv:
        b += b"".join(struct.pack("<2f", p[0], p[1]) for p in CUBE_V)
    return b


PNG_2X2 = bytes.fromhex(
    "89504e470d0a1a0a0000000d4948445200000002000000020802000000fdd49a73000000114944415478"
    "9c63f8cfc0c0f01f8c8018001df003fdd3d07d260000000049454e44ae426082")


def gltf_seeds(root):
    b = cube_buffer()
    uri = "data:application/octet-stream;base64," + base64.b64encode(b).decode()
    put(root, "gltf", "datauri.gltf", json.dumps(gltf_doc(uri, len(b))))
    b32 = cube_buffer(short_indices=False)
    uri = "data:application/gltf-buffer;base64," + base64.b64encode(b32).decode()
    put(root, "gltf", "datauri_u32.gltf", json.dumps(gltf_doc(uri, len(b32), short_indices=False), indent=1))
    bu = cube_buffer(with_uv=True)
    img = "data:image/png;base64," + base64.b64encode(PNG_2X2).decode()
    uri = "data:application/octet-stream;base64," + base64.b64encode(bu).decode()
    put(root, "gltf", "textured.gltf", json.dumps(gltf_doc(uri, len(bu), True, img)))
    # External files present in the fuzz scratch folder: b.bin (4 KiB) and t.png.
    put(root, "gltf", "external.gltf", json.dumps(gltf_doc("b.bin", 4096, True, "t.png")))
    put(root, "gltf", "traversal.gltf", json.dumps(gltf_doc("../b.bin", 4096)))


def glb(doc, binary):
    js = json.dumps(doc).encode()
    js += b" " * (-len(js) % 4)
    binary += b"\0" * (-len(binary) % 4)
    body = struct.pack("<I4s", len(js), b"JSON") + js + struct.pack("<I4s", len(binary), b"BIN\0") + binary
    return struct.pack("<4sII", b"glTF", 2, 12 + len(body)) + body


def glb_seeds(root):
    b = cube_buffer()
    put(root, "glb", "cube.glb", glb(gltf_doc(None, len(b)), b))
    bu = cube_buffer(with_uv=True)
    off = len(bu) + (-len(bu) % 4)
    doc = gltf_doc(None, off + len(PNG_2X2), True, None)
    doc["images"] = [{"bufferView": 3, "mimeType": "image/png"}]
    doc["bufferViews"].append({"buffer": 0, "byteOffset": off, "byteLength": len(PNG_2X2)})
    put(root, "glb", "textured.glb", glb(doc, bu + b"\0" * (off - len(bu)) + PNG_2X2))
    doc = gltf_doc(None, len(b))
    doc["bufferViews"][0]["byteStride"] = 12
    doc["meshes"][0]["primitives"].append({"attributes": {"POSITION": 0}, "indices": 1})
    doc["nodes"] = [{"mesh": 0, "matrix": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1], "children": [1]},
                    {"mesh": 0, "scale": [2, 2, 2], "rotation": [0, 0, 0, 1]}]
    put(root, "glb", "strided_children.glb", glb(doc, b))


def feature_seeds(root):
    put(root, "features", "edges.txt", "0 1\n1 2\n# comment\n\n5 6   # trailing\r\n3 25\n")
    put(root, "features", "dropped.txt", "26 21\n 0\t5\n")
    put(root, "features", "bad.txt", "0 x\n")


def pipeline_seeds(root):
    # tetrahedron
    tet = bytes([4, 7, 0, 0, 0, 0, 20, 0, 0, 0, 20, 0, 0, 0, 20, 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3])
    put(root, "pipeline", "tetra", tet)
    # cube from the byte layout
    cube = bytes([8, 7, 0]) + b"".join(bytes([x * 10, y * 10, z * 10]) for x, y, z in CUBE_V)
    cube += b"".join(bytes(t) for t in CUBE_T)
    put(root, "pipeline", "cube", cube)
    put(root, "pipeline", "cube_flipdup", cube + bytes([255]))
    put(root, "pipeline", "cube_tiny", bytes([8, 0, 0]) + cube[3:])
    put(root, "pipeline", "cube_offset", bytes([8, 7, 6]) + cube[3:])
    # strip of a grid
    grid = bytes([12, 7, 0]) + b"".join(bytes([i * 10, j * 10, (i * j) % 3]) for j in range(3) for i in range(4))
    for j in range(2):
        for i in range(3):
            a = j * 4 + i
            grid += bytes([a, a + 1, a + 5, a, a + 5, a + 4])
    put(root, "pipeline", "grid", grid)


def main():
    root = sys.argv[1]
    obj_seeds(root)
    ply_seeds(root)
    off_seeds(root)
    stl_seeds(root)
    gltf_seeds(root)
    glb_seeds(root)
    feature_seeds(root)
    pipeline_seeds(root)


if __name__ == "__main__":
    main()
