"""A scripted participant for a whole study session in a real browser (headless Chromium
through chromedriver and Selenium). One tab stays on the page while the study starts a new
participant node per block (and after a crash): the page reconnects, and the script reads the
instructions, plays the practice, and walks the legible path to red in every trial, waiting
--think ms before each key like a person reading the maze.

  study_browser.py URL --stop-file PATH [--think MS] [--path 19,18,17,14,9,10] [--timeout S]

Runs until PATH exists; then prints one JSON line: {"results": [...], "moves": n}.
"""
import argparse
import json
import os
import sys
import time

from selenium.webdriver.common.by import By

from participant_browser import body, browser, key_for


def main():
    p = argparse.ArgumentParser()
    p.add_argument("url")
    p.add_argument("--stop-file", required=True)
    p.add_argument("--think", type=float, default=150)
    p.add_argument("--path", default="19,18,17,14,9,10")
    p.add_argument("--timeout", type=float, default=600)
    p.add_argument("--screenshot-between", default="", help="PNG of the first end of a block that is not the last")
    a = p.parse_args()
    path = [int(x) for x in a.path.split(",")]
    driver = browser()
    results, moves, last, clicked = [], 0, None, (None, 0.0)
    started = time.time()
    try:
        while not os.path.exists(a.stop_file):
            if time.time() - started > a.timeout:
                raise SystemExit(f"no stop file after {a.timeout} s; page: {body(driver)}")
            try:
                if driver.current_url in ("about:blank", "data:,"):
                    driver.get(a.url)
                state = body(driver)
            except Exception:
                time.sleep(0.2)
                try:
                    driver.get(a.url)
                except Exception:
                    pass
                continue
            phase = state["phase"]
            if phase in ("instructions", "practice"):
                button = "start" if phase == "instructions" else "begin"
                # One click per screen: the phase changes once the node has taken it.
                if clicked[0] != (phase, state["trial"]) or time.time() - clicked[1] > 2:
                    try:
                        driver.find_element(By.ID, button).click()
                        clicked = ((phase, state["trial"]), time.time())
                    except Exception:
                        pass
            elif phase == "your-move":
                here = (state["practice"], state["run"], state["trial"], state["step"])
                if here != last:
                    time.sleep(a.think / 1000)
                    layout = driver.execute_script("return layout;")
                    key = key_for(layout, path, int(state["cell"]), layout["red"])
                    driver.find_element(By.TAG_NAME, "body").send_keys(key)
                    moves += 1
                    last = here
            elif phase in ("trial-over", "session-over"):
                entry = {"trial": state["trial"], "practice": state["practice"],
                         "result": driver.find_element(By.ID, "result").text}
                if not results or results[-1] != entry:
                    results.append(entry)
                status = driver.find_element(By.ID, "status").text
                if phase == "session-over" and a.screenshot_between and "next one" in status:
                    driver.save_screenshot(a.screenshot_between)
                    a.screenshot_between = ""
            time.sleep(0.01)
    finally:
        driver.quit()
    print(json.dumps({"results": results, "moves": moves}))


if __name__ == "__main__":
    sys.exit(main())
