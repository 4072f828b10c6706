"""Write the paper's open question, answered, into docs/fit.md: ``python -m tools.paper_fit``.

The section between the markers is :meth:`bench.fit.paper.PaperAnswer.markdown` of
:func:`bench.fit.paper.answer_paper_question`; ``tests/fit/test_fit_paper.py`` fails when the document is
out of date.
"""

from pathlib import Path

from bench.fit.paper import answer_paper_question

DOC = Path(__file__).resolve().parents[1] / "docs" / "fit.md"
BEGIN = "<!-- generated: the paper's question (python -m tools.paper_fit) -->\n"
END = "<!-- end of generated section -->"


def main() -> None:
    """Replace the generated section of docs/fit.md with the study's current result."""
    text = DOC.read_text(encoding="utf-8")
    head, rest = text.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    DOC.write_text(
        head + BEGIN + "\n" + answer_paper_question().markdown() + "\n" + END + tail, encoding="utf-8"
    )
    print(f"wrote {DOC}")


if __name__ == "__main__":
    main()
