#!/usr/bin/env python3
"""Patch a Blitz3D (.b3d) file so that assimp converts it cleanly.

B3D is a chunked format: every chunk is a 4-char tag, an int32 little-endian
byte length and a body. Some chunks contain child chunks after a fixed header:

    BB3D  int32 version,                   then children (TEXS, BRUS, NODE)
    NODE  cstring name, 10 floats (40 B),  then children (MESH, BONE, KEYS, ANIM, NODE)
    MESH  int32 brush id,                  then children (VRTS, TRIS)

The patcher rebuilds the chunk tree, so chunk lengths of every ancestor are
recomputed when a child's size changes. Two fixes are applied:

  * ANIM (int32 flags, int32 frames, float fps): fps is set to --fps
    (the ninja ships with fps = 0, which makes key times infinite).
  * TEXS (repeated: cstring file, int32 flags, int32 blend, 5 floats):
    each file name is reduced to its basename (the ninja ships with absolute
    Windows paths such as C:/work/ninja/enemyninja/nskinbl.jpg).

Stdlib only. Usage: patch-b3d.py IN.b3d OUT.b3d [--fps 25]
Running it on an already patched file is a no-op.
"""
import argparse
import struct
import sys

CONTAINERS = {b"BB3D", b"NODE", b"MESH"}


def header_len(tag, body):
    """Size of the fixed header before child chunks in a container chunk."""
    if tag == b"BB3D":
        return 4
    if tag == b"MESH":
        return 4
    if tag == b"NODE":
        return body.index(b"\0") + 1 + 40
    raise ValueError(tag)


def basename(path):
    return path.replace("\\", "/").rsplit("/", 1)[-1]


class Patcher:
    def __init__(self, fps):
        self.fps = fps
        self.log = []

    def patch_texs(self, body):
        out = bytearray()
        o = 0
        while o < len(body):
            end = body.index(b"\0", o)
            name = body[o:end].decode("latin-1")
            new = basename(name)
            if new != name:
                self.log.append("TEXS: %r -> %r" % (name, new))
            out += new.encode("latin-1") + b"\0"
            o = end + 1
            out += body[o:o + 28]  # flags, blend, x, y, sx, sy, rotation
            o += 28
        return bytes(out)

    def patch_anim(self, body):
        flags, frames, fps = struct.unpack_from("<iif", body, 0)
        if fps != self.fps:
            self.log.append("ANIM: frames=%d fps %g -> %g" % (frames, fps, self.fps))
        return struct.pack("<iif", flags, frames, self.fps) + body[12:]

    def chunks(self, data):
        """Rebuild a sequence of sibling chunks."""
        out = bytearray()
        o = 0
        while o < len(data):
            if len(data) - o < 8:
                raise ValueError("truncated chunk header at %d" % o)
            tag = data[o:o + 4]
            (length,) = struct.unpack_from("<i", data, o + 4)
            body = data[o + 8:o + 8 + length]
            if len(body) != length:
                raise ValueError("truncated chunk %r at %d" % (tag, o))
            out += self.chunk(tag, body)
            o += 8 + length
        return bytes(out)

    def chunk(self, tag, body):
        if tag in CONTAINERS:
            h = header_len(tag, body)
            body = body[:h] + self.chunks(body[h:])
        elif tag == b"TEXS":
            body = self.patch_texs(body)
        elif tag == b"ANIM":
            body = self.patch_anim(body)
        return tag + struct.pack("<i", len(body)) + body


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("input")
    ap.add_argument("output")
    ap.add_argument("--fps", type=float, default=25.0)
    a = ap.parse_args()
    data = open(a.input, "rb").read()
    if data[:4] != b"BB3D":
        sys.exit("%s: not a B3D file" % a.input)
    p = Patcher(a.fps)
    out = p.chunks(data)
    if not any(l.startswith("ANIM") for l in p.log) and b"ANIM" not in out:
        print("warning: no ANIM chunk found", file=sys.stderr)
    with open(a.output, "wb") as f:
        f.write(out)
    for line in p.log:
        print("patch-b3d: " + line)
    print("patch-b3d: %d -> %d bytes" % (len(data), len(out)))


if __name__ == "__main__":
    main()
