"""One way every plot script writes its PNG: matplotlib at the given DPI, then pngquant (Debian's
pngquant, tools/install-deps.sh) to a 256-colour palette, written in place of the final name only
when whole. The line plots look the same and take 40 % of the bytes (docs/eval/thesis/cure_s1.png
369 576 -> 141 935), which keeps docs/ within its 6 MB. Without pngquant the full PNG is kept
and a note says so once."""
import os
import shutil
import subprocess
import sys

_warned = False


def save_png(fig, path, dpi):
    global _warned
    tmp = path + ".tmp.png"
    fig.savefig(tmp, dpi=dpi)
    exe = shutil.which("pngquant")
    if exe:
        small = path + ".q.png"
        r = subprocess.run([exe, "256", "--speed", "3", "--force", "--skip-if-larger",
                            "--output", small, tmp], capture_output=True, text=True)
        if r.returncode == 0 and os.path.exists(small):
            os.replace(small, tmp)
        elif r.returncode not in (0, 98, 99):  # 98/99: no smaller result, the full one is kept
            sys.stderr.write("pngsave: pngquant failed on %s (%s); kept the full PNG\n"
                             % (path, r.stderr.strip()))
    elif not _warned:
        sys.stderr.write("pngsave: pngquant not installed (tools/install-deps.sh); PNGs at full size\n")
        _warned = True
    os.replace(tmp, path)
