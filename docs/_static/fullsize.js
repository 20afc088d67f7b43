// knotgraph docs: each gallery figure links to its image file, to see it at full size.
document.addEventListener("DOMContentLoaded", function () {
  document.querySelectorAll("img.sphx-glr-single-img, img.sphx-glr-multi-img").forEach(function (img) {
    if (img.closest("a")) {
      return;
    }
    var link = document.createElement("a");
    link.href = img.getAttribute("src");
    link.className = "knotgraph-fullsize";
    link.title = "Open at full size";
    img.parentNode.insertBefore(link, img);
    link.appendChild(img);
  });
});
