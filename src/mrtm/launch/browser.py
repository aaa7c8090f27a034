"""Headless Chromium (Debian's chromium and chromium-driver, driven by Selenium) for the
tests and the demo's screenshot, and an operator's login to the Robot Guide Interface."""
from __future__ import annotations

from pathlib import Path

__all__ = ["CHROMIUM", "chromium", "log_in"]

CHROMIUM = Path("/usr/bin/chromium")
CHROMEDRIVER = Path("/usr/bin/chromedriver")
_FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
          "--disable-background-networking", "--disable-component-update", "--disable-sync",
          "--disable-dev-shm-usage")


def chromium(*flags: str, size=(1280, 900), network_log: bool = False):
    """A headless Chromium; ``network_log`` keeps DevTools' network events for
    ``browser.get_log("performance")`` (the status of every response, cross-origin too)."""
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    opts = webdriver.ChromeOptions()
    opts.binary_location = str(CHROMIUM)
    for flag in (*_FLAGS, f"--window-size={size[0]},{size[1]}", *flags):
        opts.add_argument(flag)
    if network_log:
        opts.set_capability("goog:loggingPrefs", {"performance": "ALL"})
    return webdriver.Chrome(service=Service(str(CHROMEDRIVER)), options=opts)


def log_in(browser, url: str, secret_file, timeout: float = 10.0) -> None:
    """Log in at ``url``'s login page with the secret in ``secret_file``, as an operator
    does; AssertionError if the page does not open."""
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import WebDriverWait
    browser.get(url.rstrip("/") + "/login")
    browser.find_element(By.ID, "secret").send_keys(Path(secret_file).read_text().strip())
    browser.find_element(By.ID, "login").click()
    WebDriverWait(browser, timeout).until(
        lambda b: b.find_elements(By.ID, "logout"),
        message=f"the page did not open after logging in at {url}")
