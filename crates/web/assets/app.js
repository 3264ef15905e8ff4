// prefsched: the only script. While a round runs it polls the round's status and reloads the
// page when the round is over; every page works without it (a <noscript> refresh does the same).
(function () {
  var box = document.getElementById("progress");
  if (!box) return;
  var url = box.getAttribute("data-status");
  var bar = box.querySelector("progress");
  var text = box.querySelector(".progress-text");
  function poll() {
    fetch(url, { headers: { "Accept": "application/json" } })
      .then(function (r) { return r.json(); })
      .then(function (s) {
        if (!s.running) { window.location.reload(); return; }
        if (bar && s.steps > 0) { bar.max = s.steps; bar.value = s.done; }
        if (text) text.textContent = s.message;
        setTimeout(poll, 400);
      })
      .catch(function () { setTimeout(poll, 1000); });
  }
  setTimeout(poll, 300);
})();
