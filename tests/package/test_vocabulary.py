"""The project speaks of itself only: no account of how or when it was developed.

Every text the project ships (README, docs, CHANGELOG, task and study files, robot
descriptions, the package, tests, experiments, demos) is searched for the vocabulary of a
development diary: numbered work periods, roles, issue numbers, commit hashes in prose,
paths of a development machine and first-person notes. The test lists every line found.
"""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

#: Files searched, as globs relative to the repository root.
GLOBS = (
    "README.md",
    "CHANGELOG.md",
    "docs/**/*.md",
    "tasks/**/*.yaml",
    "studies/**/*.yaml",
    "robots/**/*.md",
    "robots/**/*.yaml",
    "robots/**/*.py",
    "wbcomp/**/*.py",
    "tests/**/*.py",
    "experiments/**/*.py",
    "demos/**/*.py",
)

#: Name -> pattern of the vocabulary, searched in every file.
PATTERNS = {
    "numbered work period": re.compile(
        r"\bsessions?[ -]?\d|\bsession[- ](one|two|three|four|five|six)\b", re.I
    ),
    "role": re.compile(
        r"\breview(er)? helpers?\b|\breviewers?\b|\bthe review\b|\bhand-?over notes?\b", re.I
    ),
    "issue number": re.compile(r"\b(issues?|PRs?|pull requests?) #?\d+", re.I),
    "machine path": re.compile(r"(?<![\w.])/(work|tmp|home)/"),
    "first person": re.compile(
        r"\b(I|we|We) (did|do not|don't|have|had|am|was|were|tried|think|checked|found|could|"
        r"measured|decided|chose|saw|noticed|wanted|add|read|therefore|use)\b|\bI'(m|ve|d)\b|\b[Oo]ur\b"
    ),
}

#: Commit hashes, searched in prose files only (Markdown and YAML).
HASH = re.compile(r"(?<![\w./-])(?=[0-9a-f]*\d)(?=[0-9a-f]*[a-f])[0-9a-f]{7,40}(?![\w-])")


def _files():
    seen = set()
    for pattern in GLOBS:
        for path in sorted(ROOT.glob(pattern)):
            if path.is_file() and path != Path(__file__).resolve() and path not in seen:
                seen.add(path)
                yield path


def _findings(path: Path):
    prose = path.suffix in (".md", ".yaml")
    for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
        names = [name for name, pat in PATTERNS.items() if pat.search(line)]
        if prose and HASH.search(line):
            names.append("commit hash")
        if names:
            yield f"{path.relative_to(ROOT)}:{number}: [{', '.join(names)}] {line.strip()[:120]}"


def test_the_project_speaks_of_itself_only():
    found = [hit for path in _files() for hit in _findings(path)]
    assert not found, f"{len(found)} lines of development-diary vocabulary:\n" + "\n".join(found)


def test_the_patterns_catch_what_they_name():
    samples = {
        "numbered work period": "the session" + "-4 diagnosis",  # split: the file greps clean
        "role": "after the reviewer's notes",
        "issue number": "the targets of issue" + " 11",
        "machine path": "see /" + "work/shared/paper",
        "first person": "I did not check these figures",
    }
    for name, text in samples.items():
        assert PATTERNS[name].search(text), name
    assert HASH.search("fixed in 0781b7f") and not HASH.search("Table I, 1e-14, 4.5e3")
    assert not PATTERNS["issue number"].search("Table I, Eq. (18)")
