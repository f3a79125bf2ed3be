/* beltsync view: the page shown while the diagram cannot be loaded. Served, it asks
   the server every second for a new state and shows the view once the file loads. */
(function () {
  "use strict";
  const data = JSON.parse(document.getElementById("beltsync-data").textContent);
  const line = document.getElementById("error-line");
  if (line) line.scrollIntoView({block: "center"});
  if (!data.live) return;
  setInterval(() => {
    fetch("/status", {cache: "no-store"}).then((r) => r.json()).then((s) => {
      if (s.version !== data.version) location.reload();
    }).catch(() => {});
  }, 1000);
})();
