"""The ontology files tog ships. ``SHIPPED`` is the TaskGrasp ontology built from the paper."""
from pathlib import Path

HERE = Path(__file__).resolve().parent
SHIPPED = HERE / "taskgrasp.ttl"
