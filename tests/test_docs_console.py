"""The docs checker itself (:mod:`tests.docs_console`): what it parses and what it lets pass."""

from __future__ import annotations

from tests.docs_console import blocks, missing

PAGE = """# A page

```
$ ega thing --a 1 \\
  --b 2
first line
time [s]: total 1.5
$ echo hi
hi
```

<!-- check: slow -->
```
$ slow one
```

<!-- check: needs ega-panda -->
```
$ ega run --embodiment panda
```

```
not a console block
```

<!-- check: recorded from here -->
```
$ old bench
```
"""


def test_blocks_commands_continuations_and_marks(tmp_path):
    page = tmp_path / "p.md"
    page.write_text(PAGE)
    found = blocks(page)
    assert [(b.mode, b.needs) for b in found] == [("run", ""), ("slow", ""),
                                                  ("run", "ega-panda"), ("recorded", "")]
    first = found[0].commands
    assert [c.text for c in first] == ["ega thing --a 1 \\\n  --b 2", "echo hi"]
    assert first[0].shown == ["first line", "time [s]: total 1.5"] and first[1].shown == ["hi"]


def test_times_may_change_counts_may_not():
    printed = "first line\ntime [s]: total 9.25\n3 attempts, 12 ms\n"
    assert missing(["first line", "time [s]: total 1.5", "..."], printed) == []
    assert missing(["first line!"], printed) == ["first line!"]
    assert missing(["time [s]: capture 1.5"], printed) == ["time [s]: capture 1.5"]
    rows = ["variant  rounds  att/min", "ega          2     14.4"]
    assert missing(rows, "variant  rounds  att/min\nega          2     20.1\n") == []
    assert missing(rows, "variant  rounds  att/min\nega          3     14.4\n") == [rows[1]]


def test_a_block_checked_by_another_test(tmp_path):
    page = tmp_path / "p.md"
    page.write_text("<!-- check: by tests/x.py -->\n```\n$ ega memory merge a b\nok\n```\n"
                    "```\n$ next\n```\n")
    first, second = blocks(page)
    assert (first.mode, first.by) == ("by", "tests/x.py")
    assert (second.mode, second.by) == ("run", "")
