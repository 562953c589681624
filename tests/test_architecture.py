"""docs/architecture.md: its worked example runs as written, and its claims about the layout hold."""

import re
from pathlib import Path

import numpy as np

DOC = Path(__file__).resolve().parents[1] / "docs" / "architecture.md"


def test_worked_example_runs_as_written():
    """Every Python block of the page, in order, in one namespace; afterwards the example's model
    equals the shipped soft finger and the registry lists it."""
    from pinograsp.contact_models import CONTACT_MODELS, SoftFingerContact, make_contact_model

    blocks = re.findall(r"```python\n(.*?)```", DOC.read_text(), flags=re.S)
    assert len(blocks) == 2
    namespace: dict = {}
    try:
        for block in blocks:
            exec(compile(block, str(DOC), "exec"), namespace)
        mine = make_contact_model("my_soft_finger", mu=0.4, num_edges=8, gamma=0.003)
        shipped = SoftFingerContact(0.4, 8, torsion=0.003)
        rng = np.random.default_rng(0)
        p, n = rng.normal(size=(4, 3)), rng.normal(size=(4, 3))
        n /= np.linalg.norm(n, axis=1, keepdims=True)
        np.testing.assert_array_equal(mine.wrenches(p, n, 0.05), shipped.wrenches(p, n, 0.05))
    finally:
        CONTACT_MODELS.pop("my_soft_finger", None)


def test_every_registry_named_in_the_doors_table_exists():
    from pinograsp.contact_models import CONTACT_MODELS
    from pinograsp.methods import METHODS
    from pinograsp.objectives import TERMS
    from pinograsp.outputs import WRITERS

    text = DOC.read_text()
    for name in ("CONTACT_MODELS", "TERMS", "METHODS", "WRITERS"):
        assert f"`{name}`" in text
    assert {"point", "soft_finger"} <= set(CONTACT_MODELS)
    assert {"epsilon", "epsilon_linf", "inverse_condition", "isotropy", "volume"} == set(TERMS)
    assert {
        "pso", "pswarm", "hybrid", "pswarm_hybrid", "memetic", "cmaes", "cmaes_hybrid", "cmaes_race"
    } == set(METHODS)
    assert {"figures", "json", "glb", "obj"} == set(WRITERS)


def test_every_module_is_named_in_the_layers_table():
    """Each module and subpackage of pinograsp is in one layer of the table (or in the line
    after it: the drawing modules and resources), and the table names no module that is gone."""
    package = DOC.parents[1] / "pinograsp"
    text = DOC.read_text()
    table = text[text.index("## The layers, bottom up"):text.index("## The doors")]
    named = set(re.findall(r"`([a-z_0-9]+)/?`", table))
    modules = {p.stem for p in package.glob("*.py") if p.stem not in ("__init__", "__main__")}
    packages = {p.name for p in package.iterdir() if (p / "__init__.py").is_file()}
    missing = sorted((modules | packages) - named)
    assert not missing, f"docs/architecture.md's layers do not name: {', '.join(missing)}"
    rows = [line for line in table.splitlines() if line.startswith("| ") and "`" in line]
    listed = {m for row in rows for m in re.findall(r"`([a-z_0-9]+)/?`", row.split("|")[2])}
    assert not listed - modules - packages, "the layers table names modules that do not exist"
