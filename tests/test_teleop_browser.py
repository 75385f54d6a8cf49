"""End to end in a real headless browser: Debian's chromium driven by selenium.

The page is loaded on a phone-sized viewport, a finger drags the joystick and
the simulated robot walks; the page is closed with the finger still down and
the robot stops through the watchdog; the Sit button sits it down (the page
says so) and Stand stands it up where it sat, to walk on; the height and tilt
sliders pose the body. Locally, without
chromium, chromedriver or selenium, the tests skip with the reason; under CI
(``CI=true``) they fail instead, so that CI never passes without running them.
"""

import asyncio
import math
import os
import shutil
import tempfile
import threading
import time

import pytest

import pentapod_kin as pk

IN_CI = os.environ.get("CI") == "true"
ROBOT = pk.Robot()
#: Phone viewport, CSS pixels (an iPhone 12-15 in portrait) and its pixel ratio.
PHONE = {"width": 390, "height": 844, "deviceScaleFactor": 2, "mobile": True}
#: Longest wait for the page or the robot to do something, seconds.
PATIENCE = 20.0
#: How far the joystick is pushed, as a fraction of its radius.
PUSH = 0.9


def require(condition, reason):
    if condition:
        return
    if IN_CI:
        pytest.fail(f"CI=true, so the browser test must run, but {reason}")
    pytest.skip(reason)


def wait_for(condition, what):
    deadline = time.monotonic() + PATIENCE
    while time.monotonic() < deadline:
        if condition():
            return
        time.sleep(0.05)
    raise AssertionError(f"timed out after {PATIENCE} s waiting for {what}")


class ServerThread:
    """A TeleopServer on loopback, in its own event loop on a background thread."""

    def __init__(self, **options):
        from pentapod_kin.teleop import TeleopServer

        async def make():
            server = TeleopServer(ROBOT, port=0, **options)
            await server.start()
            return server

        self.loop = asyncio.new_event_loop()
        self.thread = threading.Thread(target=self.loop.run_forever, daemon=True)
        self.thread.start()
        self.server = asyncio.run_coroutine_threadsafe(make(), self.loop).result(PATIENCE)

    def close(self):
        asyncio.run_coroutine_threadsafe(self.server.close(), self.loop).result(PATIENCE)
        self.loop.call_soon_threadsafe(self.loop.stop)
        self.thread.join(PATIENCE)
        self.loop.close()


@pytest.fixture
def server():
    require(_import("aiohttp"), "aiohttp is not installed (the teleop extra)")
    running = ServerThread()
    yield running.server
    running.close()


def _import(name):
    try:
        __import__(name)
    except ImportError:
        return False
    return True


@pytest.fixture
def browser():
    require(_import("selenium"), "selenium is not installed (python -m pip install selenium)")
    chromium = shutil.which("chromium")
    chromedriver = shutil.which("chromedriver")
    require(chromium and chromedriver, "chromium or chromedriver is not on PATH "
            "(apt-get install -y chromium chromium-driver)")
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    profile = tempfile.mkdtemp(prefix="pentapod-chromium-")
    options = webdriver.ChromeOptions()
    options.binary_location = chromium
    for flag in ["--headless=new", "--no-sandbox", "--disable-gpu", "--disable-quic",
                 "--no-first-run", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--disable-dev-shm-usage",
                 f"--user-data-dir={profile}", f"--window-size={PHONE['width']},{PHONE['height']}"]:
        options.add_argument(flag)
    driver = webdriver.Chrome(service=Service(executable_path=chromedriver), options=options)
    driver.execute_cdp_cmd("Emulation.setDeviceMetricsOverride", PHONE)
    driver.execute_cdp_cmd("Emulation.setTouchEmulationEnabled",
                           {"enabled": True, "maxTouchPoints": 5})
    try:
        yield driver
    finally:
        try:
            driver.quit()
        finally:
            shutil.rmtree(profile, ignore_errors=True)


def open_page(browser, server):
    browser.get(server.url)
    wait_for(lambda: browser.execute_script("return window.teleop && window.teleop.role")
             == "control", "the page to connect and take control")
    wait_for(lambda: browser.execute_script("return window.teleop.state !== null"),
             "the first state message")


def finger_drag(browser, element_id, dx, dy):
    """Touch the middle of an element, move by (dx, dy) CSS px and keep the finger down."""
    from selenium.webdriver.common.actions import interaction
    from selenium.webdriver.common.actions.action_builder import ActionBuilder
    from selenium.webdriver.common.actions.pointer_input import PointerInput

    rect = browser.find_element("id", element_id).rect
    x, y = rect["x"] + rect["width"] / 2, rect["y"] + rect["height"] / 2
    finger = PointerInput(interaction.POINTER_TOUCH, "finger")
    actions = ActionBuilder(browser, mouse=finger, duration=50)
    actions.pointer_action.move_to_location(int(x), int(y)).pointer_down()
    for k in range(1, 6):
        actions.pointer_action.move_to_location(int(x + dx * k / 5), int(y + dy * k / 5))
    actions.perform()
    return rect


def finger_up(browser):
    """Lift the finger that :func:`finger_drag` left down (WebDriver's release actions)."""
    from selenium.webdriver.common.actions.action_builder import ActionBuilder

    ActionBuilder(browser).clear_actions()


def test_drag_joystick_walks_and_closing_the_page_stops(browser, server, tmp_path):
    open_page(browser, server)
    rect = browser.find_element("id", "stick").rect
    finger_drag(browser, "stick", 0, -PUSH * rect["height"] / 2)  # straight up: forward
    wait_for(lambda: server.latest.body[0] > 0.05, "the robot to walk 5 cm forward")
    # FU1: frames at 10 Hz or more while touched (the page sends 20 Hz; the
    # one-second window fills first)
    wait_for(lambda: server.decoder.rate_hz() >= 15, "commands at 15 Hz or more")
    state = server.latest
    assert abs(state.body[1]) < 0.2 * state.body[0]  # forward, not sideways
    assert server.controller.target[0] > 0.8 * PUSH * server.controller.max_speed
    shown = browser.find_element("id", "pos").text
    assert int(shown.split(",")[0]) > 20, f"the page shows position {shown!r}"
    assert browser.find_element("id", "speed").text.endswith("mm/s")
    shot = os.environ.get("TELEOP_SCREENSHOT") or str(tmp_path / "teleop_phone.png")
    assert browser.save_screenshot(shot)

    browser.close()  # close the page with the finger still on the joystick
    wait_for(lambda: server.clients.controlling is None, "the server to see the page go")
    wait_for(lambda: server.controller.timed_out and not server.latest.velocity.any(),
             "the watchdog to stop the robot")
    wait_for(lambda: server.latest.contact.all(), "every foot down")
    x = server.latest.body[0]
    time.sleep(0.5)
    assert server.latest.body[0] == x and not server.latest.velocity.any()


def test_rotation_bar_and_stop_button(browser, server):
    open_page(browser, server)
    rect = browser.find_element("id", "turnbar").rect
    finger_drag(browser, "turnbar", -0.45 * rect["width"], 0)  # to the left: counter-clockwise
    wait_for(lambda: server.latest.body[5] > 0.15, "the robot to turn counter-clockwise")
    assert abs(server.latest.body[0]) < 0.01 and abs(server.latest.body[1]) < 0.01
    browser.find_element("id", "stop").click()
    wait_for(lambda: server.controller.latched and not server.latest.velocity.any(),
             "stop to halt the robot")
    wait_for(lambda: "press Stand" in browser.find_element("id", "note").text,
             "the page to say how to walk again")
    browser.find_element("id", "stand").click()
    wait_for(lambda: not server.controller.latched, "stand to release the stop")


def test_sit_and_stand_buttons(browser, server):
    from pentapod_kin.remote import Posture

    open_page(browser, server)
    rect = browser.find_element("id", "stick").rect
    finger_drag(browser, "stick", 0, -PUSH * rect["height"] / 2)
    wait_for(lambda: server.latest.body[0] > 0.02, "the robot to walk 2 cm forward")
    finger_up(browser)
    browser.find_element("id", "sit").click()
    wait_for(lambda: "sitting down" in browser.find_element("id", "mode").text,
             "the page to show the robot sitting down")
    wait_for(lambda: server.controller.posture == Posture.SITTING, "the robot to sit")
    assert server.latest.body[2] == 0.0 and not server.latest.contact.any()
    wait_for(lambda: browser.find_element("id", "mode").text == "sitting",
             "the page to show it sitting")
    assert "press Stand to stand up" in browser.find_element("id", "note").text
    assert browser.find_element("id", "margin").text == "–"
    place = server.latest.body.copy()
    browser.find_element("id", "stand").click()
    wait_for(lambda: server.controller.posture == Posture.STANDING, "the robot to stand up")
    assert abs(server.latest.body[2] - ROBOT.stand_height) < 1e-9
    assert abs(server.latest.body[0] - place[0]) < 1e-9  # stood up where it sat
    wait_for(lambda: browser.find_element("id", "mode").text == "stand",
             "the page to show it standing")
    finger_drag(browser, "stick", 0, -PUSH * rect["height"] / 2)
    wait_for(lambda: server.latest.body[0] > place[0] + 0.02, "the robot to walk on")


def set_slider(browser, element_id, value):
    """Move a range input as a finger would: its value, then the input event."""
    browser.execute_script(
        "const el = document.getElementById(arguments[0]); el.value = arguments[1];"
        "el.dispatchEvent(new Event('input', {bubbles: true}));", element_id, str(value))


def test_height_and_tilt_sliders_pose_the_simulated_body(browser, server):
    open_page(browser, server)
    set_slider(browser, "height", -30)
    set_slider(browser, "pitch", 10)
    # standing, the body follows as far as the feet where they stand can still lift
    wait_for(lambda: server.latest.body[2] < ROBOT.stand_height - 0.01
             and server.latest.body[4] > math.radians(5.0), "the body to lower and pitch")
    assert server.pose_decoder.counts.accepted >= 2 and server.pose_decoder.counts.rejected == 0
    # walking, the feet step to where the posed legs can stand, and it gets all the way
    rect = browser.find_element("id", "stick").rect
    finger_drag(browser, "stick", 0, -PUSH * rect["height"] / 2)
    want = (ROBOT.stand_height - 0.03, math.radians(10.0))
    wait_for(lambda: abs(server.latest.body[2] - want[0]) < 1e-6
             and abs(server.latest.body[4] - want[1]) < 1e-6, "the body to lower and pitch fully")
    wait_for(lambda: browser.find_element("id", "pose-dz").text == "-30 mm"
             and browser.find_element("id", "pose-pitch").text == "10°",
             "the page to show the pose reached")
    wait_for(lambda: server.latest.body[0] > 0.05, "the posed robot to walk 5 cm forward")
    finger_up(browser)
    set_slider(browser, "roll", -8)
    wait_for(lambda: abs(server.latest.body[3] + math.radians(8.0)) < 1e-6, "the body to roll")
    browser.find_element("id", "level").click()
    wait_for(lambda: not server.latest.pose_offset.any(), "Level to bring the body back")
    assert abs(server.latest.body[2] - ROBOT.stand_height) < 1e-9
