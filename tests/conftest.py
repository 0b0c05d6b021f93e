import pytest

from drillstring.geometry import paper_string


@pytest.fixture(scope="session")
def paper_geometry():
    return paper_string()
