"""The README's layout table matches the tree: every folder it names exists, and every package
folder and every test folder of the first level is named (issue 23)."""
import pathlib
import re

ROOT = pathlib.Path(__file__).resolve().parents[2]


def layout_rows():
    text = (ROOT / "README.md").read_text()
    section = text[text.index("\n## Layout\n"):]
    section = section[:section.index("\n## ", 1)]
    return re.findall(r"^\| `([^`]+)/` \|", section, flags=re.M)


def package_folders():
    for top in sorted(ROOT.glob("arm_*")):
        for init in top.rglob("__init__.py"):
            yield init.parent.relative_to(ROOT).as_posix()
    for native in ROOT.glob("arm_*/_native"):
        yield native.relative_to(ROOT).as_posix()


def test_every_folder_the_table_names_exists():
    rows = layout_rows()
    assert len(rows) > 10, "the Layout section's table was not found"
    missing = [row for row in rows if not (ROOT / row).is_dir()]
    assert not missing, f"README names folders that do not exist: {missing}"


def test_every_package_and_test_folder_is_named():
    rows = set(layout_rows())
    folders = set(package_folders()) | {p.relative_to(ROOT).as_posix() for p in (ROOT / "test").iterdir()
                                        if p.is_dir() and p.name not in ("data", "__pycache__")}
    unnamed = sorted(folders - rows)
    assert not unnamed, f"folders the README's layout table does not name: {unnamed}"

