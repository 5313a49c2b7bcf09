"""docs/output.md against the files, both ways: every dataset and attribute of a file of
each kind (modes, regions, simulate, a stepped map, a transient sweep, branches) is
documented in that kind's section, and every dataset and attribute the section lists is
in the file, apart from the rows the doc itself calls conditional (listed below, each
with the condition; each must still be in the doc, so a stale entry fails).

The doc's path notation is read as written: `/group/name` absolute, `.../name` and
`<model>/name` under any group of the section, `<placeholder>` one path component, `{a,
b}` alternatives, `*` any text within a component, a plain name after a comma in the
same cell a sibling of the previous path, `..._suffix` the previous names with the suffix
appended, `X attr a` / `X attrs a, b` attributes of X. The files are written by the CLI
(`$RUBSIM_CLI`) from small versions of black-case-a.
"""

import itertools
import re
from pathlib import Path

import h5py
import pytest

from test_rubsim import CLI, HEAD, ROOT, TRANSIENT, cli, small_case

DOC = (ROOT / "docs" / "output.md").read_text()

# Rows of a section that a file of the tested configs does not hold, with the doc's own
# condition: (kind, the start of the documented paths as the doc writes them, or
# "<path> attr <name>").
CONDITIONAL = {
    ("modes", "/modes/reduction/"): "only with reduction_cutoff_* (black-case-a has none)",
    ("regions", "/regions/whirl/<case> attr not_solved"): "present when R/C differs between contacts",
    ("regions", "/regions/mixed/"): "unequal R/C only",
    ("simulate", "/simulate/free_spin/"): "only with [spin] mode = \"free\"",
    ("simulate", "/simulate/history/stations/"): "only with record_stations_m",
    ("simulate", "/simulate attr method_reason"): "method = \"automatic\" only",
    ("transient", "/transient/stepped"): "with --stepped MAP only",
    ("branches", "/branches/periodic/"): "anisotropic, unbalanced or gravity-loaded models only",
}


def sections():
    """{kind: section text} for the sections of each file kind."""
    heads = {
        "modes": "## `rubsim modes`",
        "regions": "## `rubsim regions`",
        "simulate": "## `rubsim simulate`",
        "sweep": "## `rubsim sweep` and `rubsim merge`",
        "transient": "## `rubsim sweep` with `[sweep] mode = \"transient\"`",
        "branches": "## `rubsim branches`",
    }
    out = {}
    for kind, head in heads.items():
        start = DOC.index(head)
        end = DOC.find("\n## ", start + 1)
        out[kind] = DOC[start:] if end < 0 else DOC[start:end]
    return out


def expand(token: str):
    """`a_{x,y}_b` → [`a_x_b`, `a_y_b`] (every brace, in product)."""
    parts = re.split(r"\{([^}]*)\}", token)
    choices = [[p] if i % 2 == 0 else [c.strip() for c in p.split(",")] for i, p in enumerate(parts)]
    return ["".join(combo) for combo in itertools.product(*choices)]


def documented(kind: str, text: str):
    """(dataset patterns, {object pattern: attribute names}) of one section, as doc paths."""
    datasets, attrs = [], {}
    context = ""  # the branches section's table prefix (`/branches/<k>`, `/predictions`, …)
    for line in text.splitlines():
        lead = re.match(r"^`(/[a-z_]+(?:/[a-z_]+)*(?:/<k>)?)`(?: for each|:)", line)
        if lead:
            context = lead.group(1)
        if line.startswith("Root: "):  # branches: root datasets and attribute in prose
            paragraph = text[text.index(line):].split("\n\n")[0]
            datasets += ["/" + name for name in re.findall(r"(?<!attribute )`([a-z_]+)` \(", paragraph)]
            attrs.setdefault("/", set()).update(re.findall(r"attribute `([a-z_]+)`", paragraph))
        if not line.startswith("| `"):
            continue
        cell = line[2:].split(" | ")[0]
        previous, base = [], []
        for match in re.finditer(r"(attrs?\s+)?`([^`]+)`((?:, `[^`]+`)*)", cell):
            is_attr, first, more = match.group(1), match.group(2), match.group(3)
            names = [first] + re.findall(r"`([^`]+)`", more or "")
            if is_attr:
                target = previous[-1] if previous else "/"
                attrs.setdefault(target, set()).update(n for name in names for n in expand(name))
                continue
            for name in names:
                if name.startswith("..._"):  # `.../{jump_up, jump_down}`, `..._kind`
                    paths = [p + name[3:] for p in base]
                elif name.startswith("_") and previous:  # `least_damped_real` / `_imag`
                    paths = [p.rsplit("_", 1)[0] + name for p in previous]
                elif "/" not in name and not name.startswith("<") and previous:
                    paths = [p.rsplit("/", 1)[0] + "/" + n for p in previous[:1] for n in expand(name)]
                else:
                    if kind == "branches" and not name.startswith("/"):
                        name = f"{context}/{name}"
                    paths = expand(name)
                datasets += paths
                previous = paths
                base = base or paths
        # A trailing "X attr a" after the paths of the cell applies to the first path.
        tail = re.search(r"^`([^`]+)` attrs? (`.*)$", cell)
        if tail:
            attrs.setdefault(expand(tail.group(1))[0], set()).update(
                n for name in re.findall(r"`([^`]+)`", tail.group(2)) for n in expand(name))
            datasets = [d for d in datasets if d not in expand(tail.group(1))]
    return datasets, attrs


def regex(path: str) -> "re.Pattern[str]":
    """A doc path as a regular expression over h5py object names (no leading slash)."""
    if path.startswith("/"):
        head, body = "", path[1:]
    elif path.startswith(".../"):
        head, body = "(?:.*/)?", path[4:]
    else:
        head, body = "(?:.*/)?", path
    out = ""
    for piece in re.split(r"(<[^>]+>|\*|…)", body):
        if piece.startswith("<"):
            out += "[^/]+"
        elif piece in ("*", "…"):
            out += "[^/]*"
        else:
            out += re.escape(piece)
    return re.compile(f"^{head}{out}$")


def conditional(kind: str, path: str) -> bool:
    return any(k == kind and (path == p or (" attr " not in p and path.startswith(p))) for (k, p) in CONDITIONAL)


def walk(path: Path):
    """(datasets, {object name: attribute names}) of a file, names without a leading slash."""
    datasets, attrs = [], {}
    with h5py.File(path, "r") as f:
        attrs[""] = set(f.attrs)

        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                datasets.append(name)
                extra = set(obj.attrs) - {"units"}
            else:
                extra = set(obj.attrs)
            if extra:
                attrs[name] = extra

        f.visititems(visit)
    return datasets, attrs


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    work = tmp_path_factory.mktemp("output-doc")
    config = small_case(work)
    transient = work / "transient.toml"
    transient.write_text(HEAD + "\n" + TRANSIENT)
    out = {}
    for kind, args in {
        "modes": ["modes", str(config)],
        "regions": ["regions", str(config)],
        "simulate": ["simulate", str(config)],
        "sweep": ["sweep", str(config), "--quiet"],
        "transient": ["sweep", str(transient), "--quiet"],
        "branches": ["branches", str(config)],
    }.items():
        out[kind] = work / f"{kind}.h5"
        cli(*args, "-o", str(out[kind]), "--no-figure")
    return out


ROOT_ATTRS = set(re.findall(r"^\| `([a-z_]+)` \|", DOC[DOC.index("## Root attributes"):DOC.index("## `rubsim modes`")],
                            flags=re.M))


@pytest.mark.parametrize("kind", ["modes", "regions", "simulate", "sweep", "transient", "branches"])
def test_output_doc_matches_the_files_both_ways(files, kind):
    assert CLI.is_file()
    text = sections()[kind]
    doc_datasets, doc_attrs = documented(kind, text)
    patterns = [(p, regex(p)) for p in doc_datasets]
    datasets, attrs = walk(files[kind])
    # File → doc: every dataset matches a documented path of the section.
    undocumented = [d for d in datasets if not any(r.match(d) for _, r in patterns)]
    assert not undocumented, f"{kind}: in the file, not in docs/output.md: {undocumented}"
    # Every attribute: root ones in "Root attributes", the rest named in the section.
    assert attrs.pop("") <= ROOT_ATTRS | doc_attrs.get("/", set()), (kind, attrs)
    named = set(re.findall(r"`([a-z_]+)`", text))
    for name, found in attrs.items():
        missing = sorted(a for a in found if a not in named)
        assert not missing, f"{kind}: attributes {missing} of {name} not in docs/output.md"
    # Doc → file: every documented path (placeholders as any name) is in the file,
    # unless the doc says it is conditional.
    absent = [p for p, r in patterns if not any(r.match(d) for d in datasets) and not conditional(kind, p)]
    assert not absent, f"{kind}: in docs/output.md, not in the file: {absent}"
    objects = set(datasets) | {g.rsplit("/", 1)[0] for g in datasets if "/" in g} | set(attrs)
    for target, names in doc_attrs.items():
        if target == "/":
            continue
        r = regex(target)
        holders = [o for o in objects if r.match(o)]
        for name in names:
            if conditional(kind, f"{target} attr {name}"):
                continue
            assert any(name in attrs.get(o, set()) for o in holders), \
                f"{kind}: docs/output.md lists attr {name} of {target}, not in the file"


def test_conditional_rows_are_in_the_doc():
    # Each exemption above names a row the doc has (a stale one fails here).
    all_docs = {kind: documented(kind, text) for kind, text in sections().items()}
    for (kind, path), why in CONDITIONAL.items():
        datasets, attrs = all_docs[kind]
        if " attr " in path:
            target, name = path.split(" attr ")
            assert name in attrs.get(target, set()), (kind, path, why)
        else:
            assert any(p.startswith(path) for p in datasets), (kind, path, why)
