"""Tables of the documentation computed from the package at build time.

``.. tlfm-parameter-table::`` renders every field of `tlfm.TLFMParameters`
with its value in `TLFMParameters.paper` and its unit and meaning from
`tlfm.parameters.FIELD_INFO`, so that the page cannot drift from the code.
"""

from docutils import nodes
from docutils.statemachine import StringList
from sphinx.util.docutils import SphinxDirective

__all__ = ["ParameterTable", "parameter_table_rows", "setup"]


def parameter_table_rows():
    """Rows ``(field, value, unit, meaning)`` of the paper's parameter set.

    Returns
    -------
    list of tuple of str
    """
    from tlfm import TLFMParameters
    from tlfm.parameters import FIELD_INFO

    rows = []
    for name, value in TLFMParameters.paper().as_dict().items():
        unit, meaning = FIELD_INFO[name]
        rows.append((name, f"{value:.6g}", unit, meaning))
    return rows


def _unit(text):
    # "-" (dimensionless) would start a bullet list inside the table cell.
    return "–" if text == "-" else text.replace("^2", "²")


class ParameterTable(SphinxDirective):
    """The fields of `tlfm.TLFMParameters.paper` as a table."""

    has_content = False

    def run(self):
        lines = [".. list-table::", "   :header-rows: 1", "   :widths: 12 14 14 60", "",
                 "   * - field", "     - value", "     - unit", "     - meaning"]
        for name, value, unit, meaning in parameter_table_rows():
            lines += [f"   * - ``{name}``", f"     - {value}",
                      f"     - {_unit(unit)}", f"     - {meaning}"]
        container = nodes.container()
        self.state.nested_parse(StringList(lines, source="tlfm-parameter-table"),
                                self.content_offset, container)
        return container.children


def setup(app):
    """Register the table directives."""
    app.add_directive("tlfm-parameter-table", ParameterTable)
    return {"version": "1.0", "parallel_read_safe": True,
            "parallel_write_safe": True}
