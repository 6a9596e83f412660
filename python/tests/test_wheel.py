"""What the wheel ships: a stripped extension that needs no library outside manylinux's set but the copy of
libmujoco it carries under a soname of its own, a manylinux tag, and its README as the package description;
and that it needs no `mujoco` package."""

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


def soname(elf: bytes) -> str:
    """The DT_SONAME of a shared library."""
    found = sections(elf)
    _, dyn_off, dyn_size = found[".dynamic"]
    _, str_off, str_size = found[".dynstr"]
    strings = elf[str_off:str_off + str_size]
    for at in range(dyn_off, dyn_off + dyn_size, 16):
        tag, value = struct.unpack_from("<qQ", elf, at)
        if tag == 14:  # DT_SONAME
            return strings[value:strings.index(b"\0", value)].decode()
    return ""


def test_the_wheel_has_a_manylinux_tag_and_carries_its_own_mujoco_under_its_own_soname():
    tags = [line.split(": ", 1)[1] for line in metadata.distribution("ilnn").read_text("WHEEL").splitlines()
            if line.startswith("Tag: ")]
    assert tags and all(re.fullmatch(r"cp310-abi3-manylinux_2_\d+_x86_64", t) for t in tags), tags
    entries = dynamic_entries(extension())
    needed = {name for tag, name in entries if tag == 1}
    carried = needed - MANYLINUX_LIBS
    assert len(carried) == 1, needed
    lib_name = carried.pop()
    assert re.fullmatch(r"libmujoco-[0-9a-f]{8}\.so\.3\.17\.0", lib_name), lib_name
    assert [name for tag, name in entries if tag != 1] == ["$ORIGIN/../ilnn.libs"], entries
    lib = Path(ilnn.__file__).parent.parent / "ilnn.libs" / lib_name
    assert soname(lib.read_bytes()) == lib_name, "the carried library answers to its own soname only"
    assert {name for tag, name in dynamic_entries(lib.read_bytes()) if tag == 1} <= MANYLINUX_LIBS
    assert ilnn.mujoco_version() == "3.17.0"


def test_without_the_mujoco_package_the_experiments_and_controllers_run():
    code = (
        "import sys; sys.modules['mujoco'] = None\n"
        "import ilnn\n"
        "r = ilnn.Experiment.from_toml('examples/two_link.toml', overrides={'trials': 3}).run()\n"
        "c = ilnn.Ilnn.from_experiment('examples/two_link.toml')\n"
        "print(ilnn.mujoco_version(), r.errors[-1] < r.errors[0], c.samples)\n"
    )
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert p.stdout.split() == ["3.17.0", "True", "2000"], p.stdout
