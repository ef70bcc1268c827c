import pytest

import clshade


@pytest.fixture(scope="session")
def renderer():
    return clshade.Renderer()
