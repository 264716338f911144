"""tests/vcan/host/initramfs.py: kernel-module load order from modules.dep, busybox check."""

from __future__ import annotations

import lzma
import sys
from pathlib import Path
from types import ModuleType

import pytest

from tests.vcan.host import initramfs as initramfs_module

# Lines as depmod writes them for Debian's 6.1 kernel (dependencies of 9p and
# vcan, abridged): each line lists every module the first one needs.
MODULES_DEP = """\
kernel/fs/9p/9p.ko: kernel/net/9p/9pnet.ko kernel/fs/fscache/fscache.ko kernel/fs/netfs/netfs.ko
kernel/net/9p/9pnet.ko:
kernel/fs/netfs/netfs.ko:
kernel/fs/fscache/fscache.ko: kernel/fs/netfs/netfs.ko
kernel/net/can/can.ko:
kernel/net/can/can-raw.ko: kernel/net/can/can.ko
kernel/drivers/net/can/dev/can-dev.ko:
kernel/drivers/net/can/vcan.ko: kernel/drivers/net/can/dev/can-dev.ko
"""


@pytest.fixture(scope="module")
def initramfs() -> ModuleType:
    return initramfs_module


@pytest.fixture
def table(initramfs: ModuleType, tmp_path: Path) -> dict[str, tuple[str, list[str]]]:
    dep = tmp_path / "modules.dep"
    dep.write_text(MODULES_DEP)
    result: dict[str, tuple[str, list[str]]] = initramfs.parse_modules_dep(dep)
    return result


def test_module_names_treat_dash_and_underscore_alike(initramfs: ModuleType) -> None:
    assert initramfs.module_name("kernel/net/can/can-raw.ko") == "can_raw"
    assert initramfs.module_name("kernel/fs/9p/9p.ko.xz") == "9p"


def test_every_dependency_loads_before_the_module_needing_it(
    initramfs: ModuleType, table: dict[str, tuple[str, list[str]]]
) -> None:
    order = initramfs.load_order(["9p", "can-raw", "vcan"], table)
    names = [initramfs.module_name(rel) for rel in order]
    # netfs before fscache (fscache needs it) although 9p's line lists fscache first.
    assert names == [
        "9pnet",
        "netfs",
        "fscache",
        "9p",
        "can",
        "can_raw",
        "can_dev",
        "vcan",
    ]


def test_a_module_needed_twice_is_loaded_once(
    initramfs: ModuleType, table: dict[str, tuple[str, list[str]]]
) -> None:
    order = initramfs.load_order(["fscache", "9p", "netfs"], table)
    assert [initramfs.module_name(rel) for rel in order] == [
        "netfs",
        "fscache",
        "9pnet",
        "9p",
    ]


def test_a_module_the_kernel_lacks_is_named_in_the_error(
    initramfs: ModuleType, table: dict[str, tuple[str, list[str]]]
) -> None:
    with pytest.raises(initramfs.BuildError, match="'vxcan'.*not in modules.dep"):
        initramfs.load_order(["can", "vxcan"], table)


def test_a_malformed_modules_dep_line_is_reported_with_its_number(
    initramfs: ModuleType, tmp_path: Path
) -> None:
    dep = tmp_path / "modules.dep"
    dep.write_text("kernel/net/can/can.ko:\nkernel/net/can/can-raw.ko\n")
    with pytest.raises(initramfs.BuildError, match=r"modules.dep:2: no ':'"):
        initramfs.parse_modules_dep(dep)


def test_a_dynamically_linked_busybox_is_refused(initramfs: ModuleType) -> None:
    python = Path(sys.executable).resolve()  # an ELF with a program interpreter
    with pytest.raises(initramfs.BuildError, match="dynamically linked"):
        initramfs.check_static(python)


@pytest.mark.skipif(
    not Path("/bin/busybox").is_file(), reason="busybox-static not installed"
)
def test_debians_busybox_static_is_accepted(initramfs: ModuleType) -> None:
    initramfs.check_static(Path("/bin/busybox"))


def test_a_missing_busybox_names_the_package(
    initramfs: ModuleType, tmp_path: Path
) -> None:
    with pytest.raises(initramfs.BuildError, match="busybox-static"):
        initramfs.check_static(tmp_path / "busybox")


def test_vmlinux_is_the_xz_payload_of_the_bzimage(
    initramfs: ModuleType, tmp_path: Path
) -> None:
    elf = b"\x7fELF" + bytes(range(256)) * 64
    bzimage = tmp_path / "vmlinuz"
    # setup code, the xz stream (x86 BCJ filter, as the kernel's), trailing data
    stream = lzma.compress(
        elf,
        format=lzma.FORMAT_XZ,
        filters=[{"id": lzma.FILTER_X86}, {"id": lzma.FILTER_LZMA2}],
    )
    bzimage.write_bytes(b"\x00MZ setup" * 100 + stream + b"\x00" * 64)
    initramfs.extract_vmlinux(bzimage, tmp_path / "vmlinux")
    assert (tmp_path / "vmlinux").read_bytes() == elf


def test_a_bzimage_without_an_xz_payload_is_refused(
    initramfs: ModuleType, tmp_path: Path
) -> None:
    bzimage = tmp_path / "vmlinuz"
    bzimage.write_bytes(b"\x1f\x8b gzip kernel")
    with pytest.raises(initramfs.BuildError, match="no xz-compressed payload"):
        initramfs.extract_vmlinux(bzimage, tmp_path / "vmlinux")
