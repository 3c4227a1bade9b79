// convexdecomp hull viewer: the input mesh and its convex hulls in WebGL, turned by
// dragging and zoomed by the wheel; a list of the hulls with their concavity and vertex
// count, each shown or hidden by its box.
//
// Written by hand, with no library and no module: the page must work from file:// with
// no network, where browsers refuse ES modules (today's three.js builds are modules only).
// The scene comes from scene.js, which sets window.CONVEXDECOMP_SCENE = {mesh: {vertices,
// faces}, hulls: [{vertices, faces, concavity, color}], unit, epsilon}.
(function () {
  "use strict";
  var scene = window.CONVEXDECOMP_SCENE;
  var canvas = document.getElementById("view");
  var gl = canvas.getContext("webgl", { preserveDrawingBuffer: true, antialias: true });
  if (!gl) {
    document.getElementById("status").textContent = "This browser has no WebGL.";
    return;
  }

  var VERTEX = [
    "attribute vec3 position; attribute vec3 normal;",
    "uniform mat4 view; uniform mat4 projection; varying float shade;",
    "void main() {",
    "  vec3 n = normalize(mat3(view) * normal);",
    "  shade = 0.35 + 0.65 * abs(dot(n, normalize(vec3(0.3, 0.5, 1.0))));",
    "  gl_Position = projection * view * vec4(position, 1.0);",
    "}"].join("\n");
  var FRAGMENT = [
    "precision mediump float; uniform vec4 color; varying float shade;",
    "void main() { gl_FragColor = vec4(color.rgb * shade, color.a); }"].join("\n");

  function shader(kind, source) {
    var s = gl.createShader(kind);
    gl.shaderSource(s, source);
    gl.compileShader(s);
    if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(s));
    return s;
  }
  var program = gl.createProgram();
  gl.attachShader(program, shader(gl.VERTEX_SHADER, VERTEX));
  gl.attachShader(program, shader(gl.FRAGMENT_SHADER, FRAGMENT));
  gl.linkProgram(program);
  gl.useProgram(program);
  var at = {
    position: gl.getAttribLocation(program, "position"),
    normal: gl.getAttribLocation(program, "normal"),
    view: gl.getUniformLocation(program, "view"),
    projection: gl.getUniformLocation(program, "projection"),
    color: gl.getUniformLocation(program, "color"),
  };

  // Flat-shaded triangles: every corner its own vertex, with its face's normal.
  function upload(vertices, faces) {
    var pos = new Float32Array(faces.length * 9), nor = new Float32Array(faces.length * 9);
    for (var f = 0; f < faces.length; f++) {
      var a = vertices[faces[f][0]], b = vertices[faces[f][1]], c = vertices[faces[f][2]];
      var u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]], v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
      var n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
      var corners = [a, b, c];
      for (var k = 0; k < 3; k++) {
        for (var d = 0; d < 3; d++) {
          pos[f * 9 + k * 3 + d] = corners[k][d];
          nor[f * 9 + k * 3 + d] = n[d];
        }
      }
    }
    var buffers = { count: faces.length * 3, position: gl.createBuffer(), normal: gl.createBuffer() };
    gl.bindBuffer(gl.ARRAY_BUFFER, buffers.position);
    gl.bufferData(gl.ARRAY_BUFFER, pos, gl.STATIC_DRAW);
    gl.bindBuffer(gl.ARRAY_BUFFER, buffers.normal);
    gl.bufferData(gl.ARRAY_BUFFER, nor, gl.STATIC_DRAW);
    return buffers;
  }

  var mesh = upload(scene.mesh.vertices, scene.mesh.faces);
  var hulls = scene.hulls.map(function (h) {
    var b = upload(h.vertices, h.faces);
    b.color = h.color;
    b.visible = true;
    return b;
  });

  // The camera orbits the centre of the mesh's bounding box.
  var low = [Infinity, Infinity, Infinity], high = [-Infinity, -Infinity, -Infinity];
  scene.mesh.vertices.forEach(function (p) {
    for (var d = 0; d < 3; d++) { low[d] = Math.min(low[d], p[d]); high[d] = Math.max(high[d], p[d]); }
  });
  var centre = [0, 1, 2].map(function (d) { return (low[d] + high[d]) / 2; });
  var radius = Math.max(1e-9, Math.hypot(high[0] - low[0], high[1] - low[1], high[2] - low[2]) / 2);
  var camera = { yaw: 0.7, pitch: 0.45, distance: 2.6 * radius };

  function multiply(a, b) { // column-major 4x4
    var out = new Float32Array(16);
    for (var i = 0; i < 4; i++) for (var j = 0; j < 4; j++) {
      var s = 0;
      for (var k = 0; k < 4; k++) s += a[k * 4 + j] * b[i * 4 + k];
      out[i * 4 + j] = s;
    }
    return out;
  }
  function viewMatrix() {
    var cy = Math.cos(camera.yaw), sy = Math.sin(camera.yaw);
    var cp = Math.cos(camera.pitch), sp = Math.sin(camera.pitch);
    var rotate = new Float32Array([cy, -sy * sp, sy * cp, 0, 0, cp, sp, 0, -sy, -cy * sp,
      cy * cp, 0, 0, 0, 0, 1]);
    var toCentre = new Float32Array([1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0,
      -centre[0], -centre[1], -centre[2], 1]);
    var back = new Float32Array([1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, -camera.distance, 1]);
    return multiply(back, multiply(rotate, toCentre));
  }
  function projectionMatrix() {
    var aspect = canvas.width / canvas.height, f = 1 / Math.tan(0.4);
    var near = camera.distance / 100, far = camera.distance + 4 * radius;
    return new Float32Array([f / aspect, 0, 0, 0, 0, f, 0, 0, 0, 0, (far + near) / (near - far), -1,
      0, 0, 2 * far * near / (near - far), 0]);
  }

  function draw(buffers, color) {
    gl.uniform4fv(at.color, color);
    gl.bindBuffer(gl.ARRAY_BUFFER, buffers.position);
    gl.vertexAttribPointer(at.position, 3, gl.FLOAT, false, 0, 0);
    gl.enableVertexAttribArray(at.position);
    gl.bindBuffer(gl.ARRAY_BUFFER, buffers.normal);
    gl.vertexAttribPointer(at.normal, 3, gl.FLOAT, false, 0, 0);
    gl.enableVertexAttribArray(at.normal);
    gl.drawArrays(gl.TRIANGLES, 0, buffers.count);
  }
  function render() {
    gl.viewport(0, 0, canvas.width, canvas.height);
    gl.clearColor(1, 1, 1, 1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    gl.enable(gl.DEPTH_TEST);
    gl.uniformMatrix4fv(at.view, false, viewMatrix());
    gl.uniformMatrix4fv(at.projection, false, projectionMatrix());
    gl.disable(gl.BLEND);
    gl.depthMask(true);
    if (document.getElementById("show-mesh").checked) draw(mesh, [0.55, 0.55, 0.58, 1]);
    gl.enable(gl.BLEND);
    gl.blendFunc(gl.SRC_ALPHA, gl.ONE_MINUS_SRC_ALPHA);
    gl.depthMask(false); // see-through hulls, all of them
    hulls.forEach(function (h) { if (h.visible) draw(h, h.color.concat([0.45])); });
    gl.depthMask(true);
  }

  // The hull list: colour, concavity, vertex count; a box shows or hides each hull.
  var list = document.getElementById("hulls");
  scene.hulls.forEach(function (h, i) {
    var row = document.createElement("label");
    row.className = "hull";
    var box = document.createElement("input");
    box.type = "checkbox";
    box.checked = true;
    box.addEventListener("change", function () { hulls[i].visible = box.checked; render(); });
    var swatch = document.createElement("span");
    swatch.className = "swatch";
    swatch.style.background = "rgb(" + h.color.map(function (c) { return Math.round(255 * c); }).join(",") + ")";
    row.appendChild(box);
    row.appendChild(swatch);
    row.appendChild(document.createTextNode(" hull " + i + ": concavity " +
      h.concavity.toFixed(4) + " R, " + h.vertices.length + " vertices"));
    list.appendChild(row);
  });
  document.getElementById("show-mesh").addEventListener("change", render);

  var drag = null;
  canvas.addEventListener("mousedown", function (e) { drag = [e.clientX, e.clientY]; });
  window.addEventListener("mouseup", function () { drag = null; });
  window.addEventListener("mousemove", function (e) {
    if (!drag) return;
    camera.yaw += (e.clientX - drag[0]) * 0.01;
    camera.pitch = Math.max(-1.5, Math.min(1.5, camera.pitch + (e.clientY - drag[1]) * 0.01));
    drag = [e.clientX, e.clientY];
    render();
  });
  canvas.addEventListener("wheel", function (e) {
    e.preventDefault();
    camera.distance = Math.max(0.2 * radius, camera.distance * Math.exp(e.deltaY * 0.001));
    render();
  }, { passive: false });
  render();
  document.getElementById("status").textContent = scene.hulls.length + " hulls; drag to turn, wheel to zoom";
})();
