"""Screenshot of a page in a running headless Chromium, over the DevTools
protocol: cdp_screenshot.py URL OUT.png SECONDS (waits SECONDS after
navigating, so that rerun's web viewer has loaded and played a while).
Needs Chromium started with --remote-debugging-port=9222 and
`pip install websocket-client`."""
import json, sys, time, base64, urllib.request, websocket
url, out, wait = sys.argv[1], sys.argv[2], float(sys.argv[3])
tabs = json.load(urllib.request.urlopen("http://127.0.0.1:9222/json"))
ws = websocket.create_connection([t for t in tabs if t["type"] == "page"][0]["webSocketDebuggerUrl"], suppress_origin=True)
n = 0
def call(method, **params):
    global n
    n += 1
    ws.send(json.dumps({"id": n, "method": method, "params": params}))
    while True:
        m = json.loads(ws.recv())
        if m.get("id") == n:
            return m.get("result", {})
call("Emulation.setDeviceMetricsOverride", width=1600, height=1000, deviceScaleFactor=1, mobile=False)
call("Page.navigate", url=url)
time.sleep(wait)
data = call("Page.captureScreenshot", format="png")["data"]
open(out, "wb").write(base64.b64decode(data))
print(out)
