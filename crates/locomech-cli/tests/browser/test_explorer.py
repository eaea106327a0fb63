"""The explorer in a real headless browser: Debian's chromium driven by chromedriver over
WebDriver (selenium). Starts `locomech serve --port 0` (the binary of $LOCOMECH_BIN, else
target/debug/locomech), loads the page at 1280×800, moves a slider with the keyboard and checks
that the displayed displacement is the API's number, draws a gait with mouse events on the map
and checks the fitted ellipse and its displacement, runs and cancels a beanie sweep, and keeps
screenshots in target/artifacts/ (also on a narrow window).

Run by scripts/test (which installs chromium, chromium-driver and selenium). Without a browser
the tests fail, saying what to install.
"""

import json
import math
import os
import shutil
import subprocess
import time
import urllib.error
import urllib.request

import pytest

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", "..", ".."))
ARTIFACTS = os.path.join(os.environ.get("CARGO_TARGET_DIR", os.path.join(ROOT, "target")), "artifacts")
CHROMIUM = os.environ.get("LOCOMECH_CHROMIUM", "/usr/bin/chromium")
CHROMEDRIVER = os.environ.get("LOCOMECH_CHROMEDRIVER", "/usr/bin/chromedriver")


def binary():
    b = os.environ.get("LOCOMECH_BIN") or os.path.join(
        os.environ.get("CARGO_TARGET_DIR", os.path.join(ROOT, "target")), "debug", "locomech"
    )
    if not os.path.exists(b):
        pytest.fail(f"the locomech binary is missing at {b} (build it, or set LOCOMECH_BIN)")
    return b


@pytest.fixture(scope="module")
def server():
    proc = subprocess.Popen(
        [binary(), "serve", "--port", "0"], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True
    )
    line = proc.stderr.readline()
    assert "http://" in line, line
    base = line.split("http://")[1].split("/")[0]
    yield f"http://{base}"
    proc.terminate()
    proc.wait(timeout=20)
    assert proc.returncode == 0, f"the server stopped with {proc.returncode}"


@pytest.fixture(scope="module")
def driver():
    missing = [p for p in (CHROMIUM, CHROMEDRIVER) if not (os.path.exists(p) or shutil.which(p))]
    if missing:
        pytest.fail(
            "BROWSER TEST CANNOT RUN: missing " + ", ".join(missing)
            + " — install Debian's chromium and chromium-driver (scripts/test does: apt-get install chromium chromium-driver)"
        )
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    opts = webdriver.ChromeOptions()
    opts.binary_location = CHROMIUM
    for a in ["--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--window-size=1280,800"]:
        opts.add_argument(a)
    d = webdriver.Chrome(service=Service(CHROMEDRIVER), options=opts)
    viewport(d, 1280, 800)
    yield d
    d.quit()


def viewport(d, w, h):
    d.execute_cdp_cmd("Emulation.setDeviceMetricsOverride", {"width": w, "height": h, "deviceScaleFactor": 1, "mobile": False})


def post(base, path, body):
    req = urllib.request.Request(
        base + path, data=json.dumps(body).encode(), headers={"Content-Type": "application/json"}, method="POST"
    )
    try:
        with urllib.request.urlopen(req, timeout=30) as r:
            return json.load(r)
    except urllib.error.HTTPError as e:
        raise AssertionError(f"{path} {body}: HTTP {e.code} {e.read().decode()}") from None


def post_error(base, path, body):
    """The one-line error of a request that must fail."""
    req = urllib.request.Request(
        base + path, data=json.dumps(body).encode(), headers={"Content-Type": "application/json"}, method="POST"
    )
    try:
        urllib.request.urlopen(req, timeout=30)
    except urllib.error.HTTPError as e:
        assert e.code == 400, e.code
        return json.load(e)["error"]
    raise AssertionError(f"{path} {body} should fail")


def wait(d, cond, what, timeout=20):
    end = time.time() + timeout
    while time.time() < end:
        v = d.execute_script(cond)
        if v:
            return v
        time.sleep(0.05)
    raise AssertionError(f"timed out waiting for {what}")


def screenshot(d, name):
    os.makedirs(ARTIFACTS, exist_ok=True)
    path = os.path.join(ARTIFACTS, name)
    d.save_screenshot(path)
    return path


def gait_state(d):
    """The sliders' gait and the displayed displacement (text and full value)."""
    return d.execute_script(
        """
        const v = (k) => Number(document.getElementById('gait-sliders-' + k).value);
        const cell = (id) => { const e = document.getElementById(id); return [e.textContent, e.dataset.value]; };
        return {
          req: {amplitude: [v('B1'), v('B2')], phase: v('phase'), center: [v('c1'), v('c2')]},
          shown: ['disp-x', 'disp-y', 'disp-theta'].map(cell),
          serial: document.getElementById('gait-results').dataset.serial,
          latency: document.getElementById('gait-results').dataset.latencyMs,
        };
        """
    )


def settled(d):
    """Waits until the numbers shown belong to the sliders' current gait."""
    wait(
        d,
        """
        const v = (k) => Number(document.getElementById('gait-sliders-' + k).value);
        const shown = document.getElementById('gait-results').dataset.request;
        if (!shown) return false;
        const r = JSON.parse(shown);
        return r.amplitude[0] === v('B1') && r.amplitude[1] === v('B2') && r.phase === v('phase')
          && r.center[0] === v('c1') && r.center[1] === v('c2');
        """,
        "the numbers of the current gait",
    )


def assert_shown_is_api(d, base):
    settled(d)
    st = gait_state(d)
    api = post(base, "/api/snake/gait", st["req"])
    for (text, full), want in zip(st["shown"], api["displacement"]):
        assert float(full) == want, (full, want)
        if abs(want) >= 1e-12:
            # the text is the number to 6 significant digits
            assert abs(float(text) - want) <= 1e-5 * abs(want), (text, want)
            assert text == d.execute_script("return fmt(arguments[0])", want)
    return st


def wait_for_update(d, serial):
    return wait(
        d,
        f"const s = document.getElementById('gait-results').dataset.serial; return s && s !== {json.dumps(serial)} ? s : null",
        "the displacement to update",
    )


def test_snake_view_slider_drawing_and_screenshots(server, driver):
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.keys import Keys

    d = driver
    d.get(server + "/")
    wait(d, "return document.getElementById('gait-results').dataset.serial", "the first gait")
    wait(d, "return document.getElementById('status').textContent.startsWith('gait in')", "the map and the gait")
    assert d.execute_script("return document.getElementById('gait-warning').hidden") is False  # the unit circle crosses α1 = α2
    before = assert_shown_is_api(d, server)

    # keyboard on the sliders (each arrow is one step of 0.01)
    def press(key, arrow, times):
        el = d.find_element("id", f"gait-sliders-{key}")
        d.execute_script("arguments[0].focus()", el)
        el.send_keys(arrow * times)

    # B1 = 0.5: the circle now crosses the singular set at a slant, and the page says why
    press("B1", Keys.ARROW_LEFT, 50)
    settled(d)
    st = gait_state(d)
    assert st["req"]["amplitude"] == [0.5, 1], st["req"]
    err = post_error(server, "/api/snake/gait", st["req"])
    assert "at a slant" in err
    wait(d, f"return document.getElementById('gait-warning').textContent === {json.dumps(err)}", "the slant warning")
    assert [t for t, _ in st["shown"]] == ["—", "—", "—"], st["shown"]

    # move it clear of the singular set: the shown numbers are the API's, no warning
    press("B2", Keys.ARROW_LEFT, 50)
    press("c1", Keys.ARROW_RIGHT, 60)
    press("c2", Keys.ARROW_LEFT, 60)
    after = assert_shown_is_api(d, server)
    assert after["req"] == {"amplitude": [0.5, 0.5], "phase": -1.57, "center": [0.6, -0.6]}, after["req"]
    assert d.execute_script("return document.getElementById('gait-warning').hidden") is True
    # one more step, alone: the time from the slider's change to the new numbers on the page
    serial = after["serial"]
    press("B1", Keys.ARROW_RIGHT, 1)
    wait_for_update(d, serial)
    settled(d)
    print(f"one slider step → numbers on the page: {gait_state(d)['latency']} ms")
    screenshot(d, "explorer-snake-1280x800.png")

    # draw a circle of radius 0.35 rad about (α1, α2) = (0.6, −0.6), clear of the singular set
    canvas = d.find_element("id", "map")
    geo = d.execute_script(
        "const r = document.getElementById('map').getBoundingClientRect(); return [r.width, r.height];"
    )
    sx, sy = geo[0] / 560, geo[1] / 500  # CSS px per canvas px
    px = lambda a1, a2: ((62 + (a1 + math.pi / 2) / math.pi * 400) * sx - geo[0] / 2,
                         (12 + (math.pi / 2 - a2) / math.pi * 400) * sy - geo[1] / 2)  # offsets from the centre
    cx, cy = px(0.6, -0.6)
    r_data = 0.35
    radius = r_data / math.pi * 400 * sx
    serial = gait_state(d)["serial"]
    chain = ActionChains(d, duration=10)
    chain.move_to_element_with_offset(canvas, int(cx + radius), int(cy)).click_and_hold()
    prev = (int(cx + radius), int(cy))
    for k in range(1, 41):
        s = 2 * math.pi * k / 40
        p = (int(round(cx + radius * math.cos(s))), int(round(cy - radius * math.sin(s))))
        chain.move_by_offset(p[0] - prev[0], p[1] - prev[1])
        prev = p
    chain.release().perform()
    wait(d, "return document.getElementById('gait-sliders').dataset.drawn === '1'", "the drawn gait's fit")
    wait_for_update(d, serial)
    st = assert_shown_is_api(d, server)
    b1, b2 = st["req"]["amplitude"]
    c1, c2 = st["req"]["center"]
    assert abs(b1 - r_data) < 0.04 and abs(b2 - r_data) < 0.04, (b1, b2, r_data)
    assert abs(c1 - 0.6) < 0.03 and abs(c2 + 0.6) < 0.03, (c1, c2)
    # counter-clockwise on the screen (α2 up) is α2 lagging α1 by a quarter period the other way
    assert abs(abs(st["req"]["phase"]) - math.pi / 2) < 0.1, st["req"]["phase"]
    screenshot(d, "explorer-snake-drawn-1280x800.png")

    # another body frame: the exact displacement changes frame, the shown numbers stay the API's
    d.execute_script(
        "const s = document.getElementById('frame'); s.value = 'middle'; s.dispatchEvent(new Event('change'));"
    )
    time.sleep(0.5)
    st = gait_state(d)
    api = post(server, "/api/snake/gait", {**st["req"], "frame": "middle"})
    wait(
        d,
        f"return Number(document.getElementById('disp-x').dataset.value) === {json.dumps(api['displacement'][0])}",
        "the middle frame's displacement",
    )

    # a narrow window: the panels stack
    viewport(d, 420, 900)
    time.sleep(0.5)
    widths = d.execute_script(
        "return [...document.querySelectorAll('#view-snake .panel')].map(p => p.getBoundingClientRect().width)"
    )
    assert all(w <= 420 for w in widths), widths
    screenshot(d, "explorer-snake-narrow.png")
    viewport(d, 1280, 800)


def test_beanie_view_simulation_sweep_and_cancel(server, driver):
    from selenium.webdriver.common.keys import Keys

    d = driver
    d.get(server + "/")
    d.find_element("css selector", "[data-view=beanie]").click()
    wait(d, "return document.getElementById('band').textContent.includes('ω_nat')", "the first simulation")
    slider = d.find_element("id", "beanie-sliders-omega")
    slider.click()
    slider.send_keys(Keys.ARROW_RIGHT * 40)
    wait(d, "return document.getElementById('band').textContent.includes('ω = ' + Number(document.getElementById('beanie-sliders-omega').value).toFixed(2))", "the new ω")
    omega = float(slider.get_attribute("value"))
    sim = post(server, "/api/beanie/simulate", {"platform": "rotated-sine", "amplitude": 1, "frequency": omega, "t_end": 100, "samples": 11})
    inside = sim["omega_nat"] <= omega <= sim["omega_mod"]
    band = d.find_element("id", "band").text
    assert ("is inside" in band) == inside, band

    # a short sweep to the end
    d.execute_script(
        "document.getElementById('sweep-n').value = 30; document.getElementById('sweep-t').value = 150;"
    )
    d.find_element("id", "sweep-run").click()
    wait(d, "return document.getElementById('sweep-status').textContent.startsWith('done')", "the sweep", timeout=60)
    assert "30 frequencies" in d.find_element("id", "sweep-status").text
    screenshot(d, "explorer-beanie-1280x800.png")

    # a long sweep, cancelled
    d.execute_script(
        "document.getElementById('sweep-n').value = 1000; document.getElementById('sweep-t').value = 2000;"
    )
    d.find_element("id", "sweep-run").click()
    wait(d, "return document.getElementById('sweep-status').textContent.includes(' / ')", "progress")
    d.find_element("id", "sweep-cancel").click()
    wait(d, "return document.getElementById('sweep-status').textContent.startsWith('cancelled after')", "the cancellation", timeout=30)
    assert d.find_element("id", "sweep-run").is_enabled()


def test_platform_view_inputs_and_motion(server, driver):
    d = driver
    d.get(server + "/")
    wait(d, "return document.getElementById('gait-results').dataset.serial", "the first gait")
    d.find_element("css selector", "[data-view=platform]").click()
    mean = json.loads(
        wait(d, "return document.getElementById('pinputs-mean').dataset.mean", "the platform inputs")
    )
    st = gait_state(d)
    api = post(server, "/api/platform/inputs", {**st["req"], "samples": 200, "params": {"Ml": 1, "Mp": 1, "J": 0.1}})
    assert mean == api["mean_velocity"], (mean, api["mean_velocity"])
    assert d.execute_script("return document.getElementById('platform-warning').hidden") is True
    time.sleep(1.0)
    screenshot(d, "explorer-platform-1280x800.png")
