"""Checks that files are valid PNG images of sensible size: the signature, an IHDR chunk first, more than
10 kB, 400..4000 x 300..4000 px. As a command: png_check.py FILE... prints one line per file, exit 1 on any
error."""
import struct
import sys


def png_errors(path, name=None):
    """Returns ([errors], description) for one file."""
    name = name or path
    try:
        data = open(path, "rb").read()
    except OSError:
        return [f"{name}: missing"], ""
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        return [f"{name}: not a PNG (signature)"], ""
    errors = []
    if len(data) <= 10_000:
        errors.append(f"{name}: {len(data)} bytes, expected > 10 kB")
    if data[12:16] != b"IHDR":
        return errors + [f"{name}: no IHDR chunk first"], ""
    width, height = struct.unpack(">II", data[16:24])
    if not (400 <= width <= 4000 and 300 <= height <= 4000):
        errors.append(f"{name}: implausible size {width} x {height} px")
    return errors, f"{name}: {len(data)} bytes, {width} x {height} px"


if __name__ == "__main__":
    failed = False
    for path in sys.argv[1:]:
        errors, description = png_errors(path)
        if description:
            print(f"  {description}")
        for e in errors:
            print(e, file=sys.stderr)
        failed = failed or bool(errors)
    sys.exit(1 if failed else 0)
