"""docs/variants.md is what the engines' declarations give, and every registered variant has a row."""
from pathlib import Path

import pytest

pytest.importorskip("exudyn")

from exu_floatbeam import variant_table  # noqa: E402
from exu_floatbeam.variant_choices import ON_OFF_FIELDS, VARIANT_OBJECT_FIELDS  # noqa: E402

PAGE = Path(__file__).resolve().parents[2] / "docs" / "variants.md"


def test_the_page_is_not_stale():
    assert PAGE.read_text() == variant_table.markdown(), (
        "docs/variants.md is stale: run python -m exu_floatbeam.variant_table --write docs/variants.md")


def test_every_declared_choice_is_a_row_and_every_engine_declares_every_field():
    table = variant_table.markdown()
    for column, declaration in variant_table.declarations().items():
        assert set(declaration) == set(VARIANT_OBJECT_FIELDS) | set(ON_OFF_FIELDS), column
        for field, names in declaration.items():
            for name in names:
                assert f"| `{field}` | `{name}` |" in table, (column, field, name)


def test_the_compiled_kernels_run_only_what_the_standalone_engine_runs():
    decl = variant_table.declarations()
    standalone, compiled = decl["standalone (numpy)"], decl["standalone (compiled)"]
    for field, names in compiled.items():
        assert set(names) <= set(standalone[field]), field


def test_the_command_writes_the_page(tmp_path):
    target = tmp_path / "variants.md"
    assert variant_table.main(["--write", str(target)]) == 0
    assert target.read_text() == variant_table.markdown()
