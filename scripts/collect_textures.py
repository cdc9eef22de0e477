"""Collects photographs and textures from installed Debian packages into one folder of JPEGs
(longest side at most --max-side pixels), for `rag6d synth --textures DIR`.

Called by scripts/install-textures.sh, which installs the packages first. The selection is fixed
(sorted names, a seeded sample), so the same packages give the same folder. Writes DIR.partial and
renames it to DIR when complete; SOURCES.tsv lists every image's package, original path and licence.
"""
import argparse
import io
import os
import random
import shutil
import sys
import zipfile

from PIL import Image, ImageStat

# (package, licence, where, which files inside, how many at most)
# A `where` ending in .pk3 is a zip archive (Quake-engine game data).
SOURCES = [
    ("ukui-wallpapers", "CC-BY-SA-3.0", "/usr/share/backgrounds", None, 100),
    ("mate-backgrounds", "GPL-2+", "/usr/share/backgrounds/mate/nature", None, 100),
    ("mate-backgrounds", "GPL-2+", "/usr/share/backgrounds/mate/abstract", None, 100),
    ("gnome-backgrounds", "CC-BY-SA-3.0", "/usr/share/backgrounds/gnome", None, 100),
    ("mypaint-data-extras", "GPL-2+", "/usr/share/mypaint/backgrounds/mrmamurk", None, 100),
    ("mypaint-data-extras", "GPL-2+", "/usr/share/mypaint/backgrounds/ramon", None, 100),
    ("ufoai-textures", "GPL-2+", "/usr/share/games/ufoai/base/0textures.pk3",
     ("textures/tex_nature/", "textures/tex_material/", "textures/tex_furniture/", "textures/tex_streets/",
      "textures/tex_buildings/", "textures/tex_misc/", "textures/tex_shop/", "textures/tex_base/",
      "textures/tex_pics/"), 320),
    ("openarena-081-textures", "GPL-2+", "/usr/share/games/openarena/baseoa/pak4-textures.pk3", ("textures/",), 160),
]
IMAGE_ENDINGS = (".jpg", ".jpeg", ".png", ".tga", ".webp")
MIN_SIDE = 128       # smaller textures are icons, decals or light flares
MIN_OPAQUE = 0.95    # partly transparent images are decals (grates, leaves): skip them
MIN_CONTRAST = 6.0   # grey-level standard deviation: skip flat single-colour fills
MAX_BLACK = 0.2      # game textures with large black parts are masks, glows or arches into the void


def files_of(where, prefixes):
    """(name, bytes loader) of every image in a folder (not below it) or inside a .pk3 archive."""
    if where.endswith(".pk3"):
        archive = zipfile.ZipFile(where)
        names = sorted(n for n in archive.namelist()
                       if n.lower().endswith(IMAGE_ENDINGS) and n.startswith(prefixes))
        return [(n, lambda n=n: archive.read(n)) for n in names]
    names = sorted(n for n in os.listdir(where) if n.lower().endswith(IMAGE_ENDINGS))
    return [(n, lambda p=os.path.join(where, n): open(p, "rb").read()) for n in names]


def usable(image):
    if min(image.size) < MIN_SIDE:
        return None
    if image.mode in ("RGBA", "LA", "P"):
        rgba = image.convert("RGBA")
        alpha = rgba.getchannel("A")
        opaque = sum(c for v, c in enumerate(alpha.histogram()) if v >= 250) / (image.size[0] * image.size[1])
        if opaque < MIN_OPAQUE:
            return None
        image = rgba
    rgb = image.convert("RGB")
    grey = rgb.convert("L")
    if ImageStat.Stat(grey).stddev[0] < MIN_CONTRAST:
        return None
    if sum(grey.histogram()[:12]) > MAX_BLACK * rgb.size[0] * rgb.size[1]:
        return None
    return rgb


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", help="the texture folder to write")
    parser.add_argument("--max-side", type=int, default=1024)
    parser.add_argument("--quality", type=int, default=90)
    args = parser.parse_args()
    partial = args.out.rstrip("/") + ".partial"
    shutil.rmtree(partial, ignore_errors=True)
    os.makedirs(partial)
    rows = []
    rng = random.Random(21)
    for package, licence, where, prefixes, limit in SOURCES:
        if not os.path.exists(where):
            sys.exit(f"collect_textures: {where} (package {package}) does not exist; is the package installed?")
        candidates = files_of(where, prefixes or ("",))
        rng.shuffle(candidates)
        taken = 0
        for name, load in candidates:
            if taken >= limit:
                break
            try:
                image = Image.open(io.BytesIO(load()))
                image.load()
            except Exception as error:  # a few game textures are in formats PIL does not read: skip them
                print(f"collect_textures: skipping {where}:{name}: {error}", file=sys.stderr)
                continue
            rgb = usable(image)
            if rgb is None:
                continue
            rgb.thumbnail((args.max_side, args.max_side), Image.LANCZOS)
            stem = os.path.splitext(name)[0].replace("/", "_").replace(" ", "_")
            file = f"{package}_{stem}.jpg"
            rgb.save(os.path.join(partial, file), quality=args.quality)
            rows.append(f"{file}\t{package}\t{where}:{name}\t{licence}")
            taken += 1
        print(f"collect_textures: {package} {where}: {taken} images")
    with open(os.path.join(partial, "SOURCES.tsv"), "w") as out:
        out.write("file\tpackage\toriginal\tlicence (see /usr/share/doc/PACKAGE/copyright)\n")
        out.write("\n".join(rows) + "\n")
    shutil.rmtree(args.out, ignore_errors=True)
    os.rename(partial, args.out)
    print(f"collect_textures: {len(rows)} images in {args.out}")


if __name__ == "__main__":
    main()
