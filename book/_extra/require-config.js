// Point require.js at the copy of anywidget that the site serves itself, so the
// widget manager finds the "anywidget" module here instead of asking a CDN.
// Loaded after require.js and before the widget manager (see _config.yml).
(function () {
  var here = document.currentScript.src.replace(/[^/]*$/, "");
  window.requirejs.config({
    paths: { anywidget: here + "vendor/anywidget/index" },
  });
})();
