"""What a browser is protected from: pages that load nothing from elsewhere and run no inline script
(Content-Security-Policy), and user text that Plotly shows as text, never as markup."""

from __future__ import annotations

from typing import Any
from urllib.parse import urlsplit

import pytest

pytestmark = [pytest.mark.browser, pytest.mark.xdist_group("browser")]

#: Records the page's Content-Security-Policy violations (an init script is not subject to the policy).
RECORD_VIOLATIONS = """
window.cspViolations = [];
document.addEventListener("securitypolicyviolation", (event) => {
  window.cspViolations.push(`${event.violatedDirective} ${event.blockedURI}`);
});
"""

#: ReDoc's "API docs by Redocly" image, which its bundle always asks its CDN for (no option turns it
#: off): the policy blocks it before it is sent, and ReDoc hides it when it fails to load.
REDOC_LOGO = "https://cdn.redoc.ly/redoc/logo-mini.svg"

#: A link a user might put in free text.
LINK = '<a href="https://example.org/">evil</a>'


class Watched:
    """What a page asks for and what its console says, as they come."""

    def __init__(self, page: Any) -> None:
        self.page = page
        self.requests: list[str] = []
        self.console: list[str] = []
        page.on("request", lambda request: self.requests.append(request.url))
        page.on("console", lambda message: self.console.append(message.text))
        page.add_init_script(RECORD_VIOLATIONS)

    def outside(self) -> list[str]:
        """Requests for anything but this server (``data:`` and ``blob:`` URLs are the page's own)."""
        urls = [url for url in self.requests if urlsplit(url).scheme not in ("data", "blob")]
        return [url for url in urls if urlsplit(url).hostname != "127.0.0.1"]

    def violations(self) -> list[str]:
        return [*self.page.evaluate("window.cspViolations"), *(t for t in self.console if "Security Policy" in t)]

    def assert_local_and_within_policy(self) -> None:
        assert self.outside() == [], f"requests that left loopback: {self.outside()}"
        assert self.violations() == []


@pytest.mark.parametrize("path", ["/docs", "/redoc"])
def test_api_docs_render_every_operation_from_this_server_alone(server: Any, new_page: Any, path: str) -> None:
    operations = [
        (method.upper(), route)
        for route, methods in server.http.get("/openapi.json").json()["paths"].items()
        for method in methods
    ]
    page = new_page(server)
    watched = Watched(page)
    response = page.goto(path)
    assert "script-src 'self'" in response.headers["content-security-policy"]
    if path == "/docs":
        page.wait_for_selector(".opblock", timeout=30_000)
        shown = page.eval_on_selector_all(
            ".opblock-summary",
            "blocks => blocks.map(b => [b.querySelector('.opblock-summary-method').textContent,"
            " b.querySelector('.opblock-summary-path').dataset.path])",
        )
        assert sorted(map(tuple, shown)) == sorted(operations)
    else:
        page.wait_for_selector("[data-section-id^='tag/']", timeout=30_000)
        text = page.inner_text("body")
        for _method, route in operations:
            assert route in text
        page.wait_for_load_state("networkidle")
        # The one image ReDoc asks its CDN for was refused by the policy, not sent.
        assert watched.outside() == [REDOC_LOGO]
        assert watched.page.evaluate("window.cspViolations") == [f"img-src {REDOC_LOGO}"]
        return
    watched.assert_local_and_within_policy()


def test_dashboard_pages_run_within_the_policy(server: Any, new_page: Any) -> None:
    page = new_page(server)
    watched = Watched(page)
    for path in ("/", "/missions", "/studies", "/compare"):
        page.goto(path)
        page.wait_for_load_state("networkidle")
        watched.assert_local_and_within_policy()


def test_user_text_reaches_plotly_as_text(server: Any, new_page: Any) -> None:
    quick = {"clouds": {"enabled": False}, "monte_carlo": {"runs": 50}}
    ids = [
        server.submit({**quick, "label": LINK, "location": {"name": LINK}}),
        server.submit({**quick, "label": "plain", "location": {"name": "Warsaw 100%{y}"}}),
    ]
    for mission_id in ids:
        server.result(mission_id)
    page = new_page(server)
    watched = Watched(page)
    page.goto(f"/compare?ids={','.join(ids)}")
    page.wait_for_selector("#compare[data-plotted=true]", timeout=30_000)

    assert page.locator("#compare-plot svg a").count() == 0
    legend = page.locator("#compare-plot .legendtext").all_text_contents()
    assert sorted(legend) == sorted([f"location.name = {LINK}", "location.name = Warsaw 100%{y}"])
    page.hover("#compare-plot .scatterlayer .trace:first-child path.js-line", force=True)
    # Hover labels go through the same escaping; the label falls back into the legend when nothing differs.
    drawn = page.evaluate(
        """async (label) => {
          const { plotlyText } = await import("/static/common.js");
          const div = document.createElement("div");
          document.body.append(div);
          await window.Plotly.newPlot(div, [{ x: [0, 1], y: [0, 1], name: plotlyText(label) }], { showlegend: true });
          return [div.querySelectorAll("svg a").length, div.querySelector(".legendtext").textContent];
        }""",
        LINK,
    )
    assert drawn == [0, LINK]
    watched.assert_local_and_within_policy()
