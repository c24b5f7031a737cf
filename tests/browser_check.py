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


played = root_attributes(f"{work}/played.html")
idle = root_attributes(f"{work}/idle.html")
for name, attributes in (("played", played), ("idle", idle)):
    if attributes.get("ready") != "1":
        failures.append(f"{name} page: the script did not finish (data-ready={attributes.get('ready')})")
    if attributes.get("errors") != "0":
        failures.append(f"{name} page: {attributes.get('errors')} script error(s): "
                        f"{attributes.get('last-error', '?')}")
if not float(played.get("time", "0")) > 0.0:
    failures.append(f"played page: the time did not advance (data-time={played.get('time')})")
print(f"page played for 3 s of browser time shows t = {played.get('time')} s")
if float(idle.get("time", "-1")) != 0.0:
    failures.append(f"idle page: the time moved without play (data-time={idle.get('time')})")

for name in ("page", "strip", "torques", "workspace"):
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
