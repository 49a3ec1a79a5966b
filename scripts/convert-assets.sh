#!/usr/bin/env bash
# Rebuild assets/ (test and demo models) from two Debian packages.
#
#   libirrlicht-doc    -> assets/ninja/ninja.glb, clips.json   (Psionic's ninja)
#   assimp-testmodels  -> assets/bcn/BCN_Epileptic.glb          (54-joint human)
#                         assets/cmu/01_01.bvh                  (CMU mocap clip)
#
# Run as root on Debian 12 (bookworm) from anywhere in the repo:
#   bash scripts/convert-assets.sh
# It installs assimp-utils if missing, downloads the two .deb files into a temp
# dir (they are not committed), converts with `assimp export`, and rewrites
# everything under assets/ (idempotent: same packages give the same files).
# Licences: assets/LICENSES.md (written by this script, see below).
set -euo pipefail

SCRIPTS="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$SCRIPTS/.." && pwd)"
ASSETS="$ROOT/assets"
NINJA_FPS=25

# Versions the committed assets were made from (a different one only warns).
EXPECT_IRR=1.8.5+ds2-1
EXPECT_ASSIMP=5.2.5~ds0-1

log() { printf '[convert-assets] %s\n' "$*" >&2; }

as_root() {
  if [ "$(id -u)" -eq 0 ]; then "$@"
  elif command -v sudo >/dev/null; then sudo "$@"
  else log "need root for: $*"; exit 1; fi
}

# --- tools -----------------------------------------------------------------
command -v python3 >/dev/null || { log "python3 is required"; exit 1; }
if ! command -v assimp >/dev/null; then
  log "installing assimp-utils"
  as_root apt-get update -qq
  as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq assimp-utils
fi
ASSIMP_VER="$(dpkg-query -W -f='${Version}' assimp-utils 2>/dev/null || echo unknown)"
log "assimp-utils $ASSIMP_VER"

# --- download and unpack ---------------------------------------------------
WORK="$(mktemp -d /tmp/convert-assets.XXXXXX)"
trap 'rm -rf "$WORK"' EXIT
chmod 755 "$WORK"  # let apt's _apt user write the download (avoids a sandbox warning)
mkdir "$WORK/dl" && chmod 777 "$WORK/dl"

if ! apt-cache show libirrlicht-doc assimp-testmodels >/dev/null 2>&1; then
  as_root apt-get update -qq
fi
(cd "$WORK/dl" && apt-get download -qq libirrlicht-doc assimp-testmodels)

deb_of() { ls "$WORK"/dl/"$1"_*.deb; }
IRR_DEB="$(deb_of libirrlicht-doc)"
ASS_DEB="$(deb_of assimp-testmodels)"
IRR_VER="$(dpkg-deb -f "$IRR_DEB" Version)"
ASS_VER="$(dpkg-deb -f "$ASS_DEB" Version)"
[ "$IRR_VER" = "$EXPECT_IRR" ] || log "warning: libirrlicht-doc is $IRR_VER, assets were made from $EXPECT_IRR"
[ "$ASS_VER" = "$EXPECT_ASSIMP" ] || log "warning: assimp-testmodels is $ASS_VER, assets were made from $EXPECT_ASSIMP"
log "libirrlicht-doc $IRR_VER, assimp-testmodels $ASS_VER"

X="$WORK/x"
dpkg-deb -x "$IRR_DEB" "$X"
dpkg-deb -x "$ASS_DEB" "$X"
MEDIA="$X/usr/share/doc/libirrlicht-dev/media"
MODELS="$X/usr/share/assimp/models"
for f in "$MEDIA/ninja.b3d.gz" "$MEDIA/nskinbl.jpg" "$MEDIA/ninja animation ranges.txt" \
         "$MODELS/X/BCN_Epileptic.X" "$MODELS/X/BCN_Epileptic.txt" \
         "$MODELS/BVH/01_01.bvh" "$MODELS/BVH/01_nn.bvh.source.txt"; do
  [ -f "$f" ] || { log "missing in package: ${f#"$X"}"; exit 1; }
done

# Outputs are built in a staging dir and moved into place at the end.
OUT="$WORK/out"
mkdir -p "$OUT/ninja" "$OUT/bcn" "$OUT/cmu"

# --- ninja (B3D) -----------------------------------------------------------
# Fixes: ANIM fps 0 -> 25; TEXS absolute Windows paths -> basenames.
N="$WORK/ninja"
mkdir "$N"
gzip -dc "$MEDIA/ninja.b3d.gz" > "$N/ninja.orig.b3d"
python3 "$SCRIPTS/patch-b3d.py" --fps "$NINJA_FPS" "$N/ninja.orig.b3d" "$N/ninja.b3d" >&2
cp "$MEDIA/nskinbl.jpg" "$N/"
# The B3D has no vertex normals: -gsn generates smooth ones. (Do not add -jiv:
# with assimp 5.2.5 it de-indexes the skinned meshes, 839 -> 3021 vertices.)
(cd "$N" && assimp export ninja.b3d ninja.assimp.glb -gsn >/dev/null)
# assimp cannot embed it: the texture is written as an external uri
# ("nskinbl.jpg"), plus four unused materials/images (nskinbr/gr/wh/rd.jpg).
# glb-tidy embeds the used image, drops the unused ones and compacts the buffer.
python3 "$SCRIPTS/glb-tidy.py" "$N/ninja.assimp.glb" "$OUT/ninja/ninja.glb" >&2

# Clip table from the ranges file: frames as in the file (1-based, inclusive),
# which are the B3D key frames; in ninja.glb the time of frame f is f / 25 s.
python3 - "$MEDIA/ninja animation ranges.txt" "$OUT/ninja/clips.json" "$NINJA_FPS" <<'PY'
import json, re, sys
src, dst, fps = sys.argv[1], sys.argv[2], float(sys.argv[3])
clips = []
for line in open(src, encoding="latin-1").read().splitlines():
    m = re.match(r"\s*(\d+)\s*-\s*(\d+)\s+(\S.*?)\s*$", line)
    if m:
        clips.append({"name": m.group(3), "start": int(m.group(1)),
                      "end": int(m.group(2)), "fps": int(fps) if fps.is_integer() else fps})
if len(clips) != 20:
    sys.exit("expected 20 ranges, found %d" % len(clips))
with open(dst, "w") as f:
    f.write("[\n" + ",\n".join("  " + json.dumps(c) for c in clips) + "\n]\n")
PY
cp "$MEDIA/ninja animation ranges.txt" "$OUT/ninja/ninja-animation-ranges.txt"
cp "$X/usr/share/doc/libirrlicht-doc/copyright" "$OUT/ninja/debian-copyright.txt"

# --- BCN_Epileptic (DirectX .x) -------------------------------------------
(cd "$WORK" && cp "$MODELS/X/BCN_Epileptic.X" bcn.x && assimp export bcn.x bcn.glb >/dev/null)
# Only compacts the binary chunk (assimp leaves run-to-run varying gaps in it).
python3 "$SCRIPTS/glb-tidy.py" "$WORK/bcn.glb" "$OUT/bcn/BCN_Epileptic.glb" >&2
cp "$MODELS/X/BCN_Epileptic.txt" "$OUT/bcn/BCN_Epileptic.txt"
cp "$X/usr/share/doc/assimp-testmodels/copyright" "$OUT/bcn/debian-copyright.txt"

# --- CMU 01_01 (BVH, unchanged) -------------------------------------------
cp "$MODELS/BVH/01_01.bvh" "$OUT/cmu/01_01.bvh"
cp "$MODELS/BVH/01_nn.bvh.source.txt" "$OUT/cmu/01_nn.bvh.source.txt"
cp "$X/usr/share/doc/assimp-testmodels/copyright" "$OUT/cmu/debian-copyright.txt"

# --- LICENSES.md -----------------------------------------------------------
sha() { sha256sum "$1" | cut -c1-64; }
S_NINJA="$(sha "$MEDIA/ninja.b3d.gz")"
S_SKIN="$(sha "$MEDIA/nskinbl.jpg")"
S_BCN="$(sha "$MODELS/X/BCN_Epileptic.X")"
S_BVH="$(sha "$MODELS/BVH/01_01.bvh")"
cat > "$OUT/LICENSES.md" <<EOF
# Third-party assets

Everything under \`assets/\` comes from two Debian 12 (bookworm) packages and is
rebuilt by \`scripts/convert-assets.sh\` (assimp-utils $ASSIMP_VER \`assimp export\`, plus the
stdlib-python helpers \`scripts/patch-b3d.py\` and \`scripts/glb-tidy.py\`).
The .deb files are not committed. The texts quoted below are copied beside the
assets (\`*/debian-copyright.txt\`, \`ninja/ninja-animation-ranges.txt\`,
\`bcn/BCN_Epileptic.txt\`, \`cmu/01_nn.bvh.source.txt\`).

## ninja/ninja.glb, ninja/clips.json — "ninja" by Psionic

- Source package: \`libirrlicht-doc\` $IRR_VER (Debian main), upstream Irrlicht 1.8.5 media.
- Original files: \`usr/share/doc/libirrlicht-dev/media/ninja.b3d.gz\` (sha256 \`$S_NINJA\`),
  \`usr/share/doc/libirrlicht-dev/media/nskinbl.jpg\` (sha256 \`$S_SKIN\`),
  \`usr/share/doc/libirrlicht-dev/media/ninja animation ranges.txt\`
  (copied as \`ninja/ninja-animation-ranges.txt\`).
- Author: Psionic (http://www.psionic3d.co.uk).
- Terms, from \`ninja animation ranges.txt\`:

  > Feel free to use however you like, commercial etc, credits are Appreciated
  > as a LOT of work went into this! ;-)
  >
  > Psionic

  The package's \`usr/share/doc/libirrlicht-doc/copyright\` covers \`Files: *\`
  (the Irrlicht source tree, media included; Debian removed only the non-free
  dwarf model) with the zlib/libpng licence:

  > Permission is granted to anyone to use this software for any purpose,
  > including commercial applications, and to alter it and redistribute it
  > freely, subject to the following restrictions:
  > 1. The origin of this software must not be misrepresented; [...]
  > 2. Altered source versions must be plainly marked as such, and must not be
  > misrepresented as being the original software.
  > 3. This notice may not be removed or altered from any source distribution.

- Changes (this is an altered version):
  - B3D \`ANIM\` chunk: fps 0 → $NINJA_FPS (300 frames, key frames 1..300).
  - B3D \`TEXS\` chunk: absolute Windows paths (\`C:/work/ninja/enemyninja/nskin*.jpg\`)
    → basenames; TEXS and BB3D chunk lengths fixed accordingly.
  - Converted to glTF 2 binary with \`assimp export ninja.b3d ninja.glb -gsn\`
    (\`-gsn\`: generated smooth vertex normals; the original has none).
  - \`nskinbl.jpg\` (unchanged bytes) embedded in the .glb; the four unused
    materials/images (nskinbr/gr/wh/rd.jpg) dropped, unreferenced buffer bytes
    dropped (\`glb-tidy.py\`).
  - The 300-frame timeline is one glTF clip (\`anim\`, 12 s, frame f at f/25 s);
    \`clips.json\` lists the 20 named ranges of the ranges file (frame numbers as in
    the file, inclusive, 1-based).

## bcn/BCN_Epileptic.glb — 54-joint human

- Source package: \`assimp-testmodels\` $ASS_VER (Debian main), upstream assimp test models.
- Original file: \`usr/share/assimp/models/X/BCN_Epileptic.X\` (sha256 \`$S_BCN\`),
  description \`usr/share/assimp/models/X/BCN_Epileptic.txt\` (copied).
- Author: the ASSIMP Development Team's test-model collection (the file names no
  individual author).
- Terms, from \`usr/share/doc/assimp-testmodels/copyright\` (copied as
  \`bcn/debian-copyright.txt\`): \`Files: *\` — \`Copyright: 2006-2022, ASSIMP
  Development Team\` — \`License: BSD-3-clause\`:

  > Redistribution and use in source and binary forms, with or without
  > modification, is permitted provided that the following conditions are met:
  > 1. Redistributions of source code must retain the above copyright notice,
  > this list of conditions and the following disclaimer.
  > 2. Redistributions in binary form must reproduce the above copyright notice,
  > this list of conditions and the following disclaimer in the documentation
  > and/or other materials provided with the distribution.
  > 3. Neither the names of the copyright holders nor the names of its
  > contributors may be used to endorse or promote products derived from this
  > software without specific prior written permission.
  >
  > THIS SOFTWARE IS PROVIDED BY THE COPYRIGHT HOLDERS AND CONTRIBUTORS \`\`AS IS''
  > AND ANY EXPRESS OR IMPLIED WARRANTIES [...] ARE DISCLAIMED. [full text in
  > bcn/debian-copyright.txt]

  The same file notes: "all of Assimp is 3-clause BSD with the unfortunate
  exception of ./test/models-nonbsd." (excluded from the Debian package).
- Changes: converted to glTF 2 binary with \`assimp export BCN_Epileptic.X BCN_Epileptic.glb\`;
  \`glb-tidy.py\` then drops the unreferenced bytes assimp leaves in the binary
  chunk (no change to geometry, skin or animation).

## cmu/01_01.bvh — CMU Graphics Lab Motion Capture Database, subject 1 trial 1

- Source package: \`assimp-testmodels\` $ASS_VER.
- Original file: \`usr/share/assimp/models/BVH/01_01.bvh\` (sha256 \`$S_BVH\`),
  with \`usr/share/assimp/models/BVH/01_nn.bvh.source.txt\` (copied).
- Authors: Carnegie Mellon University Graphics Lab (capture, http://mocap.cs.cmu.edu);
  BVH conversion by Bruce Hahne (cgspeed.com).
- Terms, from \`01_nn.bvh.source.txt\` (the cgspeed ReadmeFirst), "USAGE RIGHTS":

  > CMU places no restrictions on the use of the original dataset, and I
  > (Bruce) place no additional restrictions on the use of this particular
  > BVH conversion.
  >
  > Here's the relevant paragraph from mocap.cs.cmu.edu:
  >
  >   Use this data!  This data is free for use in research and commercial
  >   projects worldwide.  If you publish results obtained using this data,
  >   we would appreciate it if you would send the citation to your
  >   published paper to jkh+mocap@cs.cmu.edu, and also would add this text
  >   to your acknowledgments section: "The data used in this project was
  >   obtained from mocap.cs.cmu.edu.  The database was created with funding
  >   from NSF EIA-0196217."

  The Debian package's copyright file lists it under \`Files: *\` (BSD-3-clause,
  ASSIMP Development Team; copied as \`cmu/debian-copyright.txt\`).
- Acknowledgment: The data used in this project was obtained from
  mocap.cs.cmu.edu. The database was created with funding from NSF EIA-0196217.
- Changes: none (copied byte for byte).
EOF

# --- install into assets/ --------------------------------------------------
mkdir -p "$ASSETS"
for d in ninja bcn cmu; do
  rm -rf "$ASSETS/$d"
  cp -r "$OUT/$d" "$ASSETS/$d"
done
cp "$OUT/LICENSES.md" "$ASSETS/LICENSES.md"
log "wrote:"
(cd "$ASSETS" && find . -type f | sort | xargs -d '\n' ls -l | awk '{printf "  %9d  %s\n", $5, $9}') >&2
log "total: $(du -sh "$ASSETS" | cut -f1)"
