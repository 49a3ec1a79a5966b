#!/usr/bin/env python3
"""Tidy a .glb written by assimp: embed images, drop unused data, compact.

assimp 5.2's glTF2 exporter (a) writes textures that are not embedded in the
source model as external `uri` references, (b) keeps materials that no mesh
uses, and (c) leaves unreferenced gaps in the binary buffer (after each
JOINTS_0 block) whose bytes vary from run to run. This tool (stdlib only):

  1. drops materials no mesh primitive uses, then textures no remaining
     material uses, then samplers/images no remaining texture uses
     (indices remapped);
  2. embeds each remaining image whose `uri` is a relative file path into the
     GLB binary chunk (new bufferView, `mimeType`, `uri` removed);
  3. rewrites the binary chunk with only the bytes bufferViews reference,
     each view 4-byte aligned, so the output is smaller and reproducible.

Usage: glb-tidy.py IN.glb OUT.glb [--image-dir DIR]
DIR (default: IN's folder) is where relative image uris are looked up.
"""
import argparse
import json
import os
import struct
import sys

MIME = {".jpg": "image/jpeg", ".jpeg": "image/jpeg", ".png": "image/png",
        ".webp": "image/webp"}


def read_glb(path):
    d = open(path, "rb").read()
    magic, version, length = struct.unpack_from("<4sII", d, 0)
    if magic != b"glTF" or version != 2:
        sys.exit("%s: not a glTF 2 binary" % path)
    o, js, bin_ = 12, None, b""
    while o < length:
        clen, ctype = struct.unpack_from("<I4s", d, o)
        chunk = d[o + 8:o + 8 + clen]
        if ctype == b"JSON":
            js = json.loads(chunk.decode("utf-8"))
        elif ctype == b"BIN\0":
            bin_ = chunk
        o += 8 + clen
    return js, bytearray(bin_)


def write_glb(path, js, bin_):
    j = json.dumps(js, separators=(",", ":")).encode("utf-8")
    j += b" " * (-len(j) % 4)
    bin_ = bytes(bin_) + b"\0" * (-len(bin_) % 4)
    total = 12 + 8 + len(j) + (8 + len(bin_) if bin_ else 0)
    with open(path, "wb") as f:
        f.write(struct.pack("<4sII", b"glTF", 2, total))
        f.write(struct.pack("<I4s", len(j), b"JSON") + j)
        if bin_:
            f.write(struct.pack("<I4s", len(bin_), b"BIN\0") + bin_)


def texture_refs(obj, out):
    """Collect textureInfo indices ({"index": n} under a *Texture key)."""
    if isinstance(obj, dict):
        for k, v in obj.items():
            if k.endswith("Texture") and isinstance(v, dict) and "index" in v:
                out.append(v)
            texture_refs(v, out)
    elif isinstance(obj, list):
        for v in obj:
            texture_refs(v, out)
    return out


def prune(js):
    prims = [p for m in js.get("meshes", []) for p in m.get("primitives", [])]
    used_m = sorted({p["material"] for p in prims if "material" in p})
    mmap = {old: new for new, old in enumerate(used_m)}
    for p in prims:
        if "material" in p:
            p["material"] = mmap[p["material"]]
    if "materials" in js:
        js["materials"] = [js["materials"][i] for i in used_m]

    refs = texture_refs(js.get("materials", []), [])
    used_t = sorted({r["index"] for r in refs})
    tmap = {old: new for new, old in enumerate(used_t)}
    for r in refs:
        r["index"] = tmap[r["index"]]
    if "textures" in js:
        js["textures"] = [js["textures"][i] for i in used_t]

    used_s = sorted({t["sampler"] for t in js.get("textures", []) if "sampler" in t})
    smap = {old: new for new, old in enumerate(used_s)}
    used_i = sorted({t["source"] for t in js.get("textures", []) if "source" in t})
    imap = {old: new for new, old in enumerate(used_i)}
    for t in js.get("textures", []):
        if "sampler" in t:
            t["sampler"] = smap[t["sampler"]]
        if "source" in t:
            t["source"] = imap[t["source"]]
    if "samplers" in js:
        js["samplers"] = [js["samplers"][i] for i in used_s]
    if "images" in js:
        js["images"] = [js["images"][i] for i in used_i]
    for key in ("materials", "textures", "samplers", "images"):
        if key in js and not js[key]:
            del js[key]
    return len(used_m), len(used_t), len(used_i)


def compact(js, bin_):
    """Keep only referenced bufferView bytes (single buffer 0), 4-aligned."""
    if len(js.get("buffers", [])) > 1:
        sys.exit("glb-tidy: more than one buffer is not supported")
    out = bytearray()
    for bv in js.get("bufferViews", []):
        if bv.get("buffer", 0) != 0:
            sys.exit("glb-tidy: bufferView on a buffer other than 0")
        start = bv.get("byteOffset", 0)
        data = bin_[start:start + bv["byteLength"]]
        out += b"\0" * (-len(out) % 4)
        bv["byteOffset"] = len(out)
        out += data
    out += b"\0" * (-len(out) % 4)
    print("glb-tidy: binary chunk %d -> %d bytes" % (len(bin_), len(out)))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("input")
    ap.add_argument("output")
    ap.add_argument("--image-dir")
    a = ap.parse_args()
    image_dir = a.image_dir or os.path.dirname(os.path.abspath(a.input))
    js, bin_ = read_glb(a.input)
    nm, nt, ni = prune(js)
    print("glb-tidy: kept %d material(s), %d texture(s), %d image(s)" % (nm, nt, ni))
    if not js.get("buffers"):
        js["buffers"] = [{"byteLength": 0}]
    for img in js.get("images", []):
        uri = img.get("uri")
        if uri is None or uri.startswith("data:"):
            continue
        path = os.path.join(image_dir, uri)
        ext = os.path.splitext(uri)[1].lower()
        if not os.path.isfile(path) or ext not in MIME:
            sys.exit("glb-tidy: cannot embed %r (missing or unknown type)" % uri)
        data = open(path, "rb").read()
        bin_ += b"\0" * (-len(bin_) % 4)
        js.setdefault("bufferViews", []).append(
            {"buffer": 0, "byteOffset": len(bin_), "byteLength": len(data)})
        bin_ += data
        del img["uri"]
        img["bufferView"] = len(js["bufferViews"]) - 1
        img["mimeType"] = MIME[ext]
        img.setdefault("name", uri)
        print("glb-tidy: embedded %s (%d bytes)" % (uri, len(data)))
    bin_ = compact(js, bin_)
    js["buffers"][0]["byteLength"] = len(bin_)
    js["buffers"][0].pop("uri", None)
    write_glb(a.output, js, bin_)


if __name__ == "__main__":
    main()
