// Typeset the mathematics that pymdownx.arithmatex (generic mode) leaves as
// \( ... \) and \[ ... \] in elements of class "arithmatex", with the KaTeX
// shipped beside this file (no network needed to read the pages).
document.addEventListener("DOMContentLoaded", function () {
  document.querySelectorAll(".arithmatex").forEach(function (element) {
    var tex = element.textContent.trim();
    var display = tex.startsWith("\\[");
    katex.render(tex.slice(2, -2), element, { displayMode: display, throwOnError: false });
  });
});
