"""What the wheel ships: a stripped extension that needs no library outside manylinux's set, a manylinux
tag, and its README as the package description."""

import re
import struct
import subprocess
import sys
from importlib import metadata
from pathlib import Path

import ilnn

#: The libraries a manylinux_2_x wheel may need without shipping them (glibc's and gcc's runtime, PEP 600).
MANYLINUX_LIBS = {
    "libc.so.6", "libm.so.6", "libdl.so.2", "librt.so.1", "libpthread.so.0", "libgcc_s.so.1",
    "ld-linux-x86-64.so.2", "libutil.so.1", "libstdc++.so.6",
}


def sections(elf: bytes) -> dict[str, tuple[int, int, int]]:
    """The sections of a 64-bit little-endian ELF file by name: (type, offset, size), from its header table."""
    assert elf[:4] == b"\x7fELF" and elf[4] == 2 and elf[5] == 1
    shoff, = struct.unpack_from("<Q", elf, 0x28)
    shentsize, shnum, shstrndx = struct.unpack_from("<HHH", elf, 0x3A)

    def header(i):
        name, kind, _, _, offset, size = struct.unpack_from("<IIQQQQ", elf, shoff + i * shentsize)
        return name, kind, offset, size
    _, _, str_off, str_size = header(shstrndx)
    table = elf[str_off:str_off + str_size]
    out = {}
    for name, kind, offset, size in map(header, range(shnum)):
        out[table[name:table.index(b"\0", name)].decode()] = (kind, offset, size)
    return out


def dynamic_entries(elf: bytes) -> list[tuple[int, str]]:
    """The (tag, string) entries of the dynamic section whose value is a .dynstr offset (NEEDED, RPATH, ...)."""
    found = sections(elf)
    _, dyn_off, dyn_size = found[".dynamic"]
    _, str_off, str_size = found[".dynstr"]
    strings = elf[str_off:str_off + str_size]
    entries = []
    for at in range(dyn_off, dyn_off + dyn_size, 16):
        tag, value = struct.unpack_from("<qQ", elf, at)
        if tag in (1, 15, 29):  # DT_NEEDED, DT_RPATH, DT_RUNPATH
            entries.append((tag, strings[value:strings.index(b"\0", value)].decode()))
    return entries


def extension() -> bytes:
    return next(Path(ilnn.__file__).parent.glob("_ilnn*.so")).read_bytes()


def test_the_extension_is_stripped_and_the_metadata_has_the_readme():
    names = sections(extension())
    assert ".text" in names and ".dynsym" in names, names
    assert not [n for n in names if n.startswith(".debug")], names
    assert ".symtab" not in names, "symbols not stripped"
    meta = metadata.metadata("ilnn")
    assert "Iterative learning neural network control" in (meta.get_payload() or "")
    assert meta["Description-Content-Type"].startswith("text/markdown")
    assert meta["License-Expression"] == "MIT OR Apache-2.0"
    files = metadata.distribution("ilnn").files or []
    assert {f.name for f in files if "licenses" in f.parts} >= {"LICENSE-MIT", "LICENSE-APACHE"}, files


def test_the_wheel_has_a_manylinux_tag_and_needs_only_manylinux_libraries():
    tags = [line.split(": ", 1)[1] for line in metadata.distribution("ilnn").read_text("WHEEL").splitlines()
            if line.startswith("Tag: ")]
    assert tags and all(re.fullmatch(r"cp310-abi3-manylinux_2_\d+_x86_64", t) for t in tags), tags
    entries = dynamic_entries(extension())
    needed = {name for tag, name in entries if tag == 1}
    assert needed and needed <= MANYLINUX_LIBS, needed
    assert not [name for tag, name in entries if tag != 1], "no run path: MuJoCo comes from the mujoco package"


def test_without_the_mujoco_package_the_import_says_what_to_install():
    code = "import sys; sys.modules['mujoco'] = None; import ilnn"
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert p.returncode != 0
    last = p.stderr.strip().splitlines()[-1]
    assert last.startswith("ImportError: ilnn needs the library of the mujoco package 3.17.0"), last
    assert "pip install mujoco==3.17.0" in last, last
