"""Checks what browser_test.sh got from Chromium (run with Debian's python3)."""
import re
import sys

from PIL import Image

work = sys.argv[1]
failures = []


def root_attributes(path):
    with open(path, encoding="utf-8") as f:
        text = f.read()
    match = re.search(r"<html([^>]*)>", text)
    if not match:
        failures.append(f"{path}: no <html> element in the dumped page")
        return {}
    return dict(re.findall(r'data-([a-z-]+)="([^"]*)"', match.group(1)))


for page in ("", "3d"):
    played = root_attributes(f"{work}/played{page}.html")
    idle = root_attributes(f"{work}/idle{page}.html")
    for name, attributes in ((f"played{page}", played), (f"idle{page}", idle)):
        if attributes.get("ready") != "1":
            failures.append(f"{name} page: the script did not finish (data-ready={attributes.get('ready')})")
        if attributes.get("errors") != "0":
            failures.append(f"{name} page: {attributes.get('errors')} script error(s): "
                            f"{attributes.get('last-error', '?')}")
        if attributes.get("resources") != "0":
            failures.append(f"{name} page: loaded {attributes.get('resources')} resource(s)")
    if page == "3d":
        if played.get("webgl") != "1":
            failures.append(f"3-D page: no WebGL context (data-webgl={played.get('webgl')})")
        elif not float(played.get("scene-drawn", "0")) > 0.02:
            failures.append(f"3-D page: the scene is blank (data-scene-drawn={played.get('scene-drawn')})")
        print(f"3-D scene: {100 * float(played.get('scene-drawn', '0')):.1f}% of the canvas drawn")
    if not int(played.get("ticks", "0")) > 0:
        failures.append(f"played{page} page: the player's timer never ran (data-ticks={played.get('ticks')})")
    elif not float(played.get("time", "0")) > 0.0:
        failures.append(f"played{page} page: the time did not advance in {played.get('ticks')} tick(s) "
                        f"(data-time={played.get('time')})")
    print(f"page{page} played for 10 s of browser time: {played.get('ticks')} tick(s), t = {played.get('time')} s")
    if float(idle.get("time", "-1")) != 0.0 or "ticks" in idle:
        failures.append(f"idle{page} page: the time moved without play (data-time={idle.get('time')})")

for name in ("page", "strip", "torques", "workspace", "page3d", "strip3d"):
    image = Image.open(f"{work}/{name}.png").convert("RGB")
    colours = image.getcolors(maxcolors=1 << 20) or []
    background = max(colours)[0] if colours else 0
    drawn = 1.0 - background / (image.width * image.height)
    if len(colours) < 16 or drawn < 0.02:
        failures.append(f"{name}.png looks blank: {len(colours)} colours, {100 * drawn:.1f}% drawn")
    else:
        print(f"{name}.png: {image.width}x{image.height}, {len(colours)} colours, {100 * drawn:.1f}% drawn")

for failure in failures:
    print("browser test:", failure, file=sys.stderr)
sys.exit(1 if failures else 0)
