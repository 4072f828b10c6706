"""Write the generated attribute tables into docs/record-format.md: ``python tools/record_format.py``.

The tables come from the field declarations in bench (``bench.records.format_tables``); the test
``tests/test_records.py::test_record_format_doc_holds_the_generated_tables`` fails when the document is
out of date.
"""

from pathlib import Path

from bench.records import format_tables

DOC = Path(__file__).resolve().parents[1] / "docs" / "record-format.md"
BEGIN = "<!-- generated: record fields -->\n"
END = "<!-- end of generated record fields -->"


def main() -> None:
    """Replace the generated section of the document with the current tables."""
    text = DOC.read_text(encoding="utf-8")
    head, rest = text.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    DOC.write_text(head + BEGIN + "\n" + format_tables() + "\n" + END + tail, encoding="utf-8")
    print(f"wrote {DOC}")


if __name__ == "__main__":
    main()
