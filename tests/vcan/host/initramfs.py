#!/usr/bin/env python3
"""Build the boot files of the vcan test VM: the initramfs (busybox, modules, /init), vmlinux.

Usage: ``tests/vcan/host/initramfs.py [VMDIR]`` (default ``build/vm``), after
``tests/vcan/host/fetch-kernel.sh`` wrote ``VMDIR/kernel.lock``.

* The modules named in ``tests/vcan/host/modules.txt`` are resolved through the
  unpacked kernel's ``modules.dep`` into load order (every dependency before the
  module needing it) and written to ``/etc/modules.order`` for ``/init``.
* ``/bin/busybox`` must be the static one (Debian ``busybox-static``): the
  initramfs has no C library.
* The archive is ``cpio -H newc`` (GNU cpio), gzip-compressed.
* ``VMDIR/vmlinux``: the kernel proper, unpacked from Debian's xz-compressed
  bzImage (what the kernel's own ``scripts/extract-vmlinux`` does, with Python's
  ``lzma``).  qemu boots it through its PVH entry point (``CONFIG_PVH=y``), which
  skips the in-guest decompression: about 4 s of wall time under emulation.

It is cached: ``VMDIR/initramfs.key`` holds a SHA-256 over every input (this
script, /init, the module files, busybox); when it matches, nothing is rebuilt.
Exit status 1 with a message naming what is missing on any failure.
"""

from __future__ import annotations

import gzip
import hashlib
import lzma
import shutil
import struct
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
BUSYBOX = Path("/bin/busybox")
PT_INTERP = 3


class BuildError(Exception):
    """A missing or unusable input; the message says which."""


def read_lock(vmdir: Path) -> dict[str, str]:
    """Return the key=value pairs of ``VMDIR/kernel.lock``."""
    lock = vmdir / "kernel.lock"
    if not lock.is_file():
        raise BuildError(f"{lock} missing: run tests/vcan/host/fetch-kernel.sh first")
    pairs = {}
    for line in lock.read_text().splitlines():
        key, sep, value = line.partition("=")
        if sep:
            pairs[key] = value
    for key in ("release", "tree"):
        if key not in pairs:
            raise BuildError(f"{lock} has no {key}= line")
    return pairs


def wanted_modules(path: Path) -> list[str]:
    """Module names from ``modules.txt`` (one per line, ``#`` comments)."""
    names = []
    for line in path.read_text().splitlines():
        name = line.split("#", 1)[0].strip()
        if name:
            names.append(name)
    return names


def module_name(rel: str) -> str:
    """``kernel/net/can/can-raw.ko`` -> ``can_raw`` (the kernel treats - and _ alike)."""
    base = rel.rsplit("/", 1)[-1]
    for suffix in (".ko", ".ko.xz", ".ko.zst", ".ko.gz"):
        if base.endswith(suffix):
            base = base[: -len(suffix)]
            break
    return base.replace("-", "_")


def parse_modules_dep(path: Path) -> dict[str, tuple[str, list[str]]]:
    """Map module name -> (file relative to the release folder, direct dependency files)."""
    table: dict[str, tuple[str, list[str]]] = {}
    for number, line in enumerate(path.read_text().splitlines(), start=1):
        rel, sep, deps = line.partition(":")
        if not sep:
            raise BuildError(f"{path}:{number}: no ':' in modules.dep line {line!r}")
        table[module_name(rel)] = (rel, deps.split())
    return table


def load_order(names: list[str], table: dict[str, tuple[str, list[str]]]) -> list[str]:
    """Files to insmod, dependencies first, each once (depth-first post-order)."""
    order: list[str] = []
    visiting: set[str] = set()

    def visit(name: str, needed_by: str) -> None:
        if name not in table:
            raise BuildError(
                f"kernel module {name!r} (needed by {needed_by}) is not in modules.dep: "
                "this kernel does not build it as a module"
            )
        rel, deps = table[name]
        if rel in order:
            return
        if name in visiting:
            raise BuildError(f"dependency cycle through module {name!r}")
        visiting.add(name)
        for dep in deps:
            visit(module_name(dep), name)
        visiting.discard(name)
        order.append(rel)

    for name in names:
        visit(name.replace("-", "_"), "tests/vcan/host/modules.txt")
    return order


def check_static(binary: Path) -> None:
    """Fail unless ``binary`` is an ELF executable without a program interpreter."""
    if not binary.is_file():
        raise BuildError(f"{binary} missing: install Debian's busybox-static")
    data = binary.read_bytes()
    if data[:5] != b"\x7fELF\x02":
        raise BuildError(f"{binary} is not a 64-bit ELF executable")
    (phoff,) = struct.unpack_from("<Q", data, 0x20)
    phentsize, phnum = struct.unpack_from("<HH", data, 0x36)
    for i in range(phnum):
        (p_type,) = struct.unpack_from("<I", data, phoff + i * phentsize)
        if p_type == PT_INTERP:
            raise BuildError(
                f"{binary} is dynamically linked (Debian's busybox, not busybox-static): "
                "the initramfs has no C library; install busybox-static"
            )


XZ_MAGIC = b"\xfd7zXZ\x00"


def extract_vmlinux(bzimage: Path, out: Path) -> None:
    """Write the ELF kernel inside the xz-compressed ``bzimage`` to ``out``."""
    data = bzimage.read_bytes()
    start = data.find(XZ_MAGIC)
    if start < 0:
        raise BuildError(
            f"{bzimage}: no xz-compressed payload (CONFIG_KERNEL_XZ expected)"
        )
    try:
        elf = lzma.LZMADecompressor(format=lzma.FORMAT_XZ).decompress(data[start:])
    except lzma.LZMAError as exc:
        raise BuildError(
            f"{bzimage}: the xz payload at byte {start} is corrupt: {exc}"
        ) from exc
    if elf[:4] != b"\x7fELF":
        raise BuildError(f"{bzimage}: the xz payload is not an ELF kernel")
    tmp = out.with_suffix(".tmp")
    tmp.write_bytes(elf)
    tmp.replace(out)


def digest(paths: list[Path], extra: str) -> str:
    """SHA-256 over the contents of ``paths`` and the string ``extra``."""
    h = hashlib.sha256(extra.encode())
    for p in paths:
        h.update(str(p).encode() + b"\0")
        h.update(hashlib.sha256(p.read_bytes()).digest())
    return h.hexdigest()


def build(vmdir: Path) -> Path:
    """Build (or reuse) ``VMDIR/initramfs.cpio.gz``; return its path."""
    lock = read_lock(vmdir)
    release = lock["release"]
    moddir = Path(lock["tree"]) / "lib" / "modules" / release
    dep_file = moddir / "modules.dep"
    if not dep_file.is_file():
        raise BuildError(
            f"{dep_file} missing: run tests/vcan/host/fetch-kernel.sh again"
        )
    order = load_order(
        wanted_modules(HERE / "modules.txt"), parse_modules_dep(dep_file)
    )
    for rel in order:
        if not rel.endswith(".ko"):
            raise BuildError(
                f"{rel} is compressed; busybox insmod needs plain .ko files"
            )
    check_static(BUSYBOX)
    bzimage = Path(lock["tree"]) / "boot" / f"vmlinuz-{release}"

    inputs = [Path(__file__).resolve(), HERE / "init", BUSYBOX, bzimage]
    inputs += [moddir / r for r in order]
    key = digest(inputs, release + "\n" + "\n".join(order))
    out = vmdir / "initramfs.cpio.gz"
    vmlinux = vmdir / "vmlinux"
    key_file = vmdir / "initramfs.key"
    if (
        out.is_file()
        and vmlinux.is_file()
        and key_file.is_file()
        and key_file.read_text().strip() == key
    ):
        return out
    extract_vmlinux(bzimage, vmlinux)

    stage = vmdir / "initramfs.d"
    shutil.rmtree(stage, ignore_errors=True)
    for d in (
        "bin",
        "dev",
        "etc",
        "proc",
        "sys",
        "out",
        "host",
        "hosttmp",
        "lib/modules",
        "tmp",
    ):
        (stage / d).mkdir(parents=True)
    shutil.copy2(BUSYBOX, stage / "bin" / "busybox")
    shutil.copy2(HERE / "init", stage / "init")
    (stage / "init").chmod(0o755)
    listed = []
    for rel in order:
        name = rel.rsplit("/", 1)[-1]
        shutil.copy2(moddir / rel, stage / "lib" / "modules" / name)
        listed.append(name)
    (stage / "etc" / "modules.order").write_text("\n".join(listed) + "\n")

    files = sorted(str(p.relative_to(stage)) for p in stage.rglob("*"))
    cpio = subprocess.run(
        ["cpio", "--create", "--format=newc", "--owner=0:0", "--quiet"],
        cwd=stage,
        input=("\n".join(files) + "\n").encode(),
        capture_output=True,
        check=False,
    )
    if cpio.returncode != 0:
        raise BuildError(f"cpio failed: {cpio.stderr.decode(errors='replace').strip()}")
    tmp = out.with_suffix(".tmp")
    tmp.write_bytes(gzip.compress(cpio.stdout, compresslevel=6, mtime=0))
    tmp.replace(out)
    shutil.rmtree(stage)
    key_file.write_text(key + "\n")
    print(
        f"vm-initramfs: {out} ({out.stat().st_size // 1024} KiB): busybox + {len(order)} modules"
    )
    print(f"vm-initramfs: load order: {' '.join(listed)}")
    print(
        f"vm-initramfs: {vmlinux} ({vmlinux.stat().st_size // 1024} KiB) from {bzimage.name}"
    )
    return out


def main(argv: list[str]) -> int:
    if len(argv) > 2 or (len(argv) == 2 and argv[1].startswith("-")):
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    vmdir = Path(argv[1] if len(argv) == 2 else "build/vm").resolve()
    try:
        build(vmdir)
    except BuildError as exc:
        print(f"vm-initramfs: FAIL: {exc}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
