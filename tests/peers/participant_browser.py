"""A scripted participant in a real browser (headless Chromium through chromedriver and
Selenium): reads the instructions, plays the practice trials, then plays the recorded trials
as the leader walking a legible path, reading the page's state from the data attributes on
<body> like an automated test must.

  participant_browser.py URL --trials N [--path 19,18,17,14,9,10] [--reload-at TRIAL:STEP]
                         [--skip TRIAL:STEP] [--screenshots DIR] [--timeout S]

Prints one JSON line: {"trials": [...results...], "reloaded": bool, "moves": n,
"latencies_ms": [key press to the next state drawn, per recorded move, as the page measured]}.
"""
import argparse
import json
import sys
import time
from collections import deque

from selenium import webdriver
from selenium.webdriver.chrome.options import Options
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.by import By
from selenium.webdriver.common.keys import Keys

DIRECTIONS = {(-1, 0): Keys.ARROW_UP, (1, 0): Keys.ARROW_DOWN, (0, -1): Keys.ARROW_LEFT, (0, 1): Keys.ARROW_RIGHT}
STAY = Keys.SPACE


def browser():
    options = Options()
    options.binary_location = "/usr/bin/chromium"
    for flag in ["--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                 "--window-size=900,1100", "--no-first-run", "--disable-background-networking"]:
        options.add_argument(flag)
    return webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=options)


def body(driver):
    # One script call, so that the attributes are read together (the page may change between
    # separate reads).
    d = driver.execute_script("return Object.assign({}, document.body.dataset);")
    return {"phase": d.get("phase"), "run": d.get("run"), "trial": d.get("trial"), "step": d.get("step"),
            "cell": d.get("cell"), "partner-cell": d.get("partnerCell"), "practice": d.get("practice"),
            "practice-done": d.get("practiceDone")}


def wait_for(driver, pred, timeout, what):
    end = time.time() + timeout
    while time.time() < end:
        try:
            state = body(driver)
            if pred(state):
                return state
        except Exception:
            pass
        time.sleep(0.01)
    raise SystemExit(f"timed out waiting for {what}; page: {body(driver)}")


def toward(layout, here, target):
    """The key of the first move of a shortest path from `here` to `target`."""
    coords = {n: (r, c) for n, r, c in layout["open"]}
    at = {v: k for k, v in coords.items()}
    first = {here: None}
    queue = deque([here])
    while queue:
        n = queue.popleft()
        if n == target:
            break
        r, c = coords[n]
        for d in DIRECTIONS:
            m = at.get((r + d[0], c + d[1]))
            if m is not None and m not in first:
                first[m] = first[n] or d
                queue.append(m)
    d = first.get(target)
    return DIRECTIONS[d] if d else STAY


def key_for(layout, path, cell, goal):
    if cell in path and path.index(cell) + 1 < len(path):
        return toward(layout, cell, path[path.index(cell) + 1])
    return toward(layout, cell, goal) if cell != goal else STAY


def main():
    p = argparse.ArgumentParser()
    p.add_argument("url")
    p.add_argument("--trials", type=int, required=True)
    p.add_argument("--path", default="19,18,17,14,9,10")
    p.add_argument("--reload-at", default="")
    p.add_argument("--skip", default="", help="TRIAL:STEP left unanswered")
    p.add_argument("--screenshots", default="")
    p.add_argument("--timeout", type=float, default=60)
    a = p.parse_args()
    path = [int(x) for x in a.path.split(",")]
    reload_at = tuple(int(x) for x in a.reload_at.split(":")) if a.reload_at else None
    skip = tuple(int(x) for x in a.skip.split(":")) if a.skip else None
    driver = browser()
    results, moves, reloaded, shots = [], 0, False, {}
    try:
        driver.get(a.url)
        wait_for(driver, lambda s: s["phase"] == "instructions", a.timeout, "the instructions")
        if a.screenshots:
            driver.save_screenshot(f"{a.screenshots}/instructions.png")
        driver.find_element(By.ID, "start").click()
        layout = driver.execute_script("return layout;")
        goal = layout["red"]
        state = wait_for(driver, lambda s: s["phase"] in ("practice", "your-move"), a.timeout, "practice")
        if state["phase"] == "practice":
            driver.find_element(By.ID, "begin").click()
            # Practice: walk to the goal; the practice ends at its introduction again, now saying
            # it is over (until the server has answered the click, the page still shows the
            # introduction as it was).
            while True:
                state = wait_for(driver, lambda s: s["phase"] == "your-move" or (s["phase"] == "practice" and s["practice-done"] == "true"), a.timeout, "a practice move")
                if state["phase"] == "practice":
                    break
                key = key_for(layout, path, int(state["cell"]), goal)
                driver.find_element(By.TAG_NAME, "body").send_keys(key)
                wait_for(driver, lambda s, st=state: (s["step"], s["trial"], s["phase"]) != (st["step"], st["trial"], "your-move"), a.timeout, "the practice move taken")
            driver.find_element(By.ID, "begin").click()
        last = None
        while True:
            state = wait_for(driver, lambda s: s["phase"] in ("your-move", "trial-over", "session-over"), a.timeout * 3, "a move")
            if state["phase"] in ("trial-over", "session-over"):
                trial = int(state["trial"])
                if not results or results[-1]["trial"] != trial:
                    text = driver.find_element(By.ID, "result").text
                    results.append({"trial": trial, "result": text, "cell": state["cell"], "partner_cell": state["partner-cell"]})
                    if a.screenshots and "result" not in shots:
                        shots["result"] = driver.save_screenshot(f"{a.screenshots}/result.png")
                if state["phase"] == "session-over":
                    break
                time.sleep(0.02)
                continue
            here = (int(state["trial"]), int(state["step"]))
            if reload_at and here == reload_at and not reloaded:
                reloaded = True
                driver.refresh()
                continue
            if skip and here == skip:
                wait_for(driver, lambda s: s["phase"] != "your-move" or (int(s["trial"]), int(s["step"])) != skip, a.timeout, "the skipped step to time out")
                continue
            if here == last:
                time.sleep(0.01)
                continue
            if a.screenshots and "move" not in shots and here[1] == 2:
                shots["move"] = driver.save_screenshot(f"{a.screenshots}/move.png")
            key = key_for(layout, path, int(state["cell"]), goal)
            driver.find_element(By.TAG_NAME, "body").send_keys(key)
            moves += 1
            last = here
        latencies = driver.execute_script("return window.keyToDrawnMs;")
    finally:
        driver.quit()
    print(json.dumps({"trials": results, "reloaded": reloaded, "moves": moves, "latencies_ms": latencies}))


if __name__ == "__main__":
    sys.exit(main())
