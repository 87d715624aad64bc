// `import duet`: the library's motion files, models, responses and tracking for Python, with
// numpy arrays in and out (python/duet/__init__.pyi lists every name with its types).
#include "bindings.hpp"

PYBIND11_MODULE(_duet, m) {
  m.doc() =
      "duet: learn a person's motion and a character's response to it.\n\n"
      "Clips are (frames, points, 3) float64 arrays in millimetres, world frame Y up, with point\n"
      "names and a frame rate. Models read and write the same files as the duet command.";
  duet::python::bind_errors(m);
  duet::python::bind_clip(m);
  duet::python::bind_models(m);
  duet::python::bind_response(m);
  duet::python::bind_track(m);
}
