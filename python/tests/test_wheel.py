"""What the wheel ships: a stripped extension and its README as the package description."""

import struct
from importlib import metadata
from pathlib import Path

import ilnn


def section_names(elf: bytes) -> list[str]:
    """The section names of a 64-bit little-endian ELF file, from its section header table."""
    assert elf[:4] == b"\x7fELF" and elf[4] == 2 and elf[5] == 1
    shoff, = struct.unpack_from("<Q", elf, 0x28)
    shentsize, shnum, shstrndx = struct.unpack_from("<HHH", elf, 0x3A)
    def header(i):
        name, _, _, _, offset, size = struct.unpack_from("<IIQQQQ", elf, shoff + i * shentsize)
        return name, offset, size
    _, str_off, str_size = header(shstrndx)
    table = elf[str_off:str_off + str_size]
    return [table[n:table.index(b"\0", n)].decode() for n, _, _ in map(header, range(shnum))]


def test_the_extension_is_stripped_and_the_metadata_has_the_readme():
    so = next(Path(ilnn.__file__).parent.glob("_ilnn*.so"))
    names = section_names(so.read_bytes())
    assert ".text" in names and ".dynsym" in names, names
    assert not [n for n in names if n.startswith(".debug")], names
    assert ".symtab" not in names, "symbols not stripped"
    meta = metadata.metadata("ilnn")
    assert "Iterative learning neural network control" in (meta.get_payload() or "")
    assert meta["Description-Content-Type"].startswith("text/markdown")
