// The library's errors as Python exceptions of matching kinds: every one derives from duet.Error
// and from the built-in a Python user would catch (ValueError for bad input, OSError for files).
#include <fmt/format.h>

#include "bindings.hpp"
#include "duet/io/error.hpp"

namespace duet::python {
namespace {

PyObject* error_type = nullptr;
PyObject* parse_error_type = nullptr;
PyObject* dimension_error_type = nullptr;
PyObject* invalid_argument_type = nullptr;
PyObject* numerical_error_type = nullptr;
PyObject* io_error_type = nullptr;

PyObject* new_type(py::module_& m, const char* name, std::initializer_list<PyObject*> bases,
                   const char* doc) {
  py::tuple base_tuple(bases.size());
  std::size_t i = 0;
  for (PyObject* b : bases) base_tuple[i++] = py::reinterpret_borrow<py::object>(b);
  const std::string qualified = fmt::format("duet.{}", name);
  PyObject* type = PyErr_NewExceptionWithDoc(qualified.c_str(), doc, base_tuple.ptr(), nullptr);
  if (type == nullptr) throw py::error_already_set();
  m.add_object(name, py::reinterpret_borrow<py::object>(type));
  return type;
}

void raise(PyObject* type, const std::exception& e, const py::dict& attributes = {}) {
  py::object instance = py::reinterpret_borrow<py::object>(type)(e.what());
  for (auto item : attributes) instance.attr(item.first) = item.second;
  PyErr_SetObject(type, instance.ptr());
}

py::object optional_int(const std::optional<std::int64_t>& value) {
  return value ? py::object(py::int_(*value)) : py::object(py::none());
}

}  // namespace

void bind_errors(py::module_& m) {
  error_type = new_type(m, "Error", {PyExc_Exception}, "Base of every error duet reports.");
  parse_error_type = new_type(
      m, "ParseError", {error_type, PyExc_ValueError},
      "A file that could not be read as its format requires. Attributes: path, line (1-based, "
      "text formats) or offset (0-based byte, binary formats) — the other is None — expected, "
      "and lenient_could_read (whether lenient=True would read it).");
  dimension_error_type =
      new_type(m, "DimensionError", {error_type, PyExc_ValueError},
               "Sizes that do not match what is needed (points, dimensions, frames). Attributes: "
               "expected, got.");
  invalid_argument_type =
      new_type(m, "InvalidArgument", {error_type, PyExc_ValueError},
               "An option or parameter outside its valid range; the message lists every problem.");
  numerical_error_type = new_type(
      m, "NumericalError", {error_type, PyExc_ArithmeticError},
      "A computation that cannot proceed on the given data (e.g. fewer frames than states).");
  io_error_type = new_type(m, "IoError", {error_type, PyExc_OSError},
                           "A file or device that could not be opened, read or written.");
  m.add_object("DuetWarning", py::reinterpret_steal<py::object>(PyErr_NewExceptionWithDoc(
                                  "duet.DuetWarning",
                                  "What a reader or a fit worked around (filled gaps, resampled "
                                  "input, a re-seeded state).",
                                  PyExc_UserWarning, nullptr)));

  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ParseError& e) {
      py::dict attributes;
      attributes["path"] = e.path();
      attributes["line"] = optional_int(e.where().line);
      attributes["offset"] = optional_int(e.where().byte_offset);
      attributes["expected"] = e.expected();
      attributes["lenient_could_read"] = e.lenient_could_read();
      raise(parse_error_type, e, attributes);
    } catch (const DimensionError& e) {
      py::dict attributes;
      attributes["expected"] = e.expected();
      attributes["got"] = e.got();
      raise(dimension_error_type, e, attributes);
    } catch (const InvalidArgument& e) {
      raise(invalid_argument_type, e);
    } catch (const NumericalError& e) {
      raise(numerical_error_type, e);
    } catch (const IoError& e) {
      raise(io_error_type, e);
    } catch (const Error& e) {
      raise(error_type, e);
    }
  });
}

}  // namespace duet::python
