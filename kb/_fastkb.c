/*  kb._fastkb: the hot path of kb/engine.py in C.

    One call runs a goal in a world module and returns every answer as a
    list of dicts, converting Python values (kb.terms) to Prolog terms and
    back without a round trip through Python per argument.  It talks to the
    engine pyswip started (the same libswipl), and is optional: kb/engine.py
    falls back to its ctypes path when this module is missing, and for any
    value this module does not handle (it then returns None *before* running
    the goal).

    The caller holds the engine lock and has attached a Prolog engine to the
    calling thread.
*/
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <SWI-Prolog.h>
#include <string.h>

static PyObject *CompoundType = NULL;   /* kb.terms.Compound */
static PyObject *VarType = NULL;        /* kb.terms.Var */
static PyObject *StringType = NULL;     /* kb.terms.String */
static PyObject *AtomCache = NULL;      /* int(atom_t) -> str, atoms registered */
static PyObject *s_functor = NULL, *s_args = NULL, *s_name = NULL, *s_value = NULL;
static PyObject *s_underscore = NULL;

#define UNSUPPORTED 2   /* put(): a value the C path does not handle */

/* ---- Python -> Prolog --------------------------------------------------- */

static int put_value(term_t t, PyObject *v, PyObject *vars);

static int
put_text(term_t t, int type, PyObject *s)
{ Py_ssize_t len;
  const char *u = PyUnicode_AsUTF8AndSize(s, &len);
  if ( !u )
  { PyErr_Clear();          /* e.g. lone surrogates: the ctypes path copes */
    return UNSUPPORTED;
  }
  return PL_put_chars(t, type|REP_UTF8, (size_t)len, u) ? 1 : 0;
}

static int
put_compound(term_t t, PyObject *c, PyObject *vars)
{ PyObject *functor = PyObject_GetAttr(c, s_functor);
  PyObject *args = PyObject_GetAttr(c, s_args);
  int rc = UNSUPPORTED;

  if ( functor && args && PyUnicode_Check(functor) && PyTuple_Check(args) &&
       PyTuple_GET_SIZE(args) > 0 )
  { Py_ssize_t n = PyTuple_GET_SIZE(args), len;
    const char *name = PyUnicode_AsUTF8AndSize(functor, &len);
    if ( !name )
    { PyErr_Clear();
    } else
    { term_t a0 = PL_new_term_refs((int)n);
      rc = 1;
      for (Py_ssize_t i = 0; i < n && rc == 1; i++)
        rc = put_value(a0+(term_t)i, PyTuple_GET_ITEM(args, i), vars);
      if ( rc == 1 )
      { atom_t a = PL_new_atom_mbchars(REP_UTF8, (size_t)len, name);
        functor_t f = PL_new_functor_sz(a, (size_t)n);
        PL_unregister_atom(a);
        rc = PL_cons_functor_v(t, f, a0) ? 1 : 0;
      }
    }
  }
  Py_XDECREF(functor);
  Py_XDECREF(args);
  if ( PyErr_Occurred() )
    PyErr_Clear();
  return rc;
}

static int
put_var(term_t t, PyObject *v, PyObject *vars)
{ PyObject *name = PyObject_GetAttr(v, s_name);
  int rc;

  if ( !name )
  { PyErr_Clear();
    return UNSUPPORTED;
  }
  if ( PyUnicode_Compare(name, s_underscore) == 0 )
  { rc = PL_put_variable(t) ? 1 : 0;
  } else
  { PyObject *ref = PyDict_GetItem(vars, name);      /* borrowed */
    if ( ref )
    { rc = PL_put_term(t, (term_t)PyLong_AsUnsignedLongLong(ref)) ? 1 : 0;
    } else
    { PyObject *r = PyLong_FromUnsignedLongLong((unsigned long long)t);
      rc = (PL_put_variable(t) && r && PyDict_SetItem(vars, name, r) == 0) ? 1 : 0;
      Py_XDECREF(r);
    }
  }
  Py_DECREF(name);
  return rc;
}

static int
put_list(term_t t, PyObject *seq, PyObject *vars)
{ Py_ssize_t n = PySequence_Fast_GET_SIZE(seq);
  PyObject **items = PySequence_Fast_ITEMS(seq);
  term_t head = PL_new_term_ref();

  if ( !PL_put_nil(t) )
    return 0;
  for (Py_ssize_t i = n-1; i >= 0; i--)
  { int rc = put_value(head, items[i], vars);
    if ( rc != 1 )
      return rc;
    if ( !PL_cons_list(t, head, t) )
      return 0;
  }
  return 1;
}

static int
put_value(term_t t, PyObject *v, PyObject *vars)
{ PyTypeObject *tp = Py_TYPE(v);

  if ( tp == &PyUnicode_Type )
    return put_text(t, PL_ATOM, v);
  if ( (PyObject*)tp == CompoundType )
    return put_compound(t, v, vars);
  if ( tp == &PyFloat_Type )
    return PL_put_float(t, PyFloat_AS_DOUBLE(v)) ? 1 : 0;
  if ( tp == &PyBool_Type )
    return PL_put_atom_chars(t, v == Py_True ? "true" : "false") ? 1 : 0;
  if ( tp == &PyLong_Type )
  { int overflow;
    long long i = PyLong_AsLongLongAndOverflow(v, &overflow);
    if ( overflow || (i == -1 && PyErr_Occurred()) )
    { PyErr_Clear();
      return UNSUPPORTED;
    }
    return PL_put_int64(t, (int64_t)i) ? 1 : 0;
  }
  if ( (PyObject*)tp == VarType )
    return put_var(t, v, vars);
  if ( tp == &PyList_Type || tp == &PyTuple_Type )
  { PyObject *seq = PySequence_Fast(v, "");
    int rc;
    if ( !seq )
    { PyErr_Clear();
      return UNSUPPORTED;
    }
    rc = put_list(t, seq, vars);
    Py_DECREF(seq);
    return rc;
  }
  if ( (PyObject*)tp == StringType )
  { PyObject *s = PyObject_GetAttr(v, s_value);
    int rc = UNSUPPORTED;
    if ( s && PyUnicode_Check(s) )
      rc = put_text(t, PL_STRING, s);
    Py_XDECREF(s);
    if ( PyErr_Occurred() )
      PyErr_Clear();
    return rc;
  }
  return UNSUPPORTED;       /* dicts, numpy scalars, ...: the ctypes path */
}

/* ---- Prolog -> Python --------------------------------------------------- */

static PyObject *
atom_text(atom_t a)
{ PyObject *key = PyLong_FromUnsignedLongLong((unsigned long long)a);
  PyObject *s;
  size_t len;
  char *chars;

  if ( !key )
    return NULL;
  s = PyDict_GetItem(AtomCache, key);                   /* borrowed */
  if ( s )
  { Py_DECREF(key);
    Py_INCREF(s);
    return s;
  }
  if ( !PL_atom_mbchars(a, &len, &chars, REP_UTF8) )
  { Py_DECREF(key);
    PyErr_SetString(PyExc_RuntimeError, "cannot read an atom's text");
    return NULL;
  }
  s = PyUnicode_DecodeUTF8(chars, (Py_ssize_t)len, "surrogatepass");
  if ( s && PyDict_Size(AtomCache) < 200000 )
  { PL_register_atom(a);      /* never recycled while cached */
    PyDict_SetItem(AtomCache, key, s);
  }
  Py_DECREF(key);
  return s;
}

static PyObject *
text_of(term_t t, int flags)
{ size_t len;
  char *chars;
  if ( !PL_get_nchars(t, &len, &chars, flags|BUF_STACK|REP_UTF8) )
  { PyErr_SetString(PyExc_RuntimeError, "cannot read text from a Prolog term");
    return NULL;
  }
  return PyUnicode_DecodeUTF8(chars, (Py_ssize_t)len, "surrogatepass");
}

static PyObject *
call1(PyObject *type, PyObject *arg)
{ PyObject *r;
  if ( !arg )
    return NULL;
  r = PyObject_CallOneArg(type, arg);
  Py_DECREF(arg);
  return r;
}

static PyObject *
get_value(term_t t)
{ switch ( PL_term_type(t) )
  { case PL_ATOM:
    { atom_t a;
      if ( !PL_get_atom(t, &a) )
        break;
      return atom_text(a);
    }
    case PL_FLOAT:
    { double d;
      if ( !PL_get_float(t, &d) )
        break;
      return PyFloat_FromDouble(d);
    }
    case PL_INTEGER:
    { int64_t i;
      if ( PL_get_int64(t, &i) )
        return PyLong_FromLongLong((long long)i);
      { PyObject *text = text_of(t, CVT_INTEGER);   /* a big integer */
        PyObject *r;
        if ( !text )
          return NULL;
        r = PyLong_FromUnicodeObject(text, 10);
        Py_DECREF(text);
        return r;
      }
    }
    case PL_TERM:
    { atom_t name;
      size_t arity;
      term_t arg = PL_new_term_ref();
      PyObject *args, *functor, *r;
      if ( !PL_get_name_arity_sz(t, &name, &arity) )
        break;
      if ( !(functor = atom_text(name)) )
        return NULL;
      if ( !(args = PyTuple_New((Py_ssize_t)arity)) )
      { Py_DECREF(functor);
        return NULL;
      }
      for (size_t i = 1; i <= arity; i++)
      { PyObject *v;
        if ( !PL_get_arg_sz(i, t, arg) || !(v = get_value(arg)) )
        { Py_DECREF(functor);
          Py_DECREF(args);
          if ( !PyErr_Occurred() )
            PyErr_SetString(PyExc_RuntimeError, "cannot read a compound's argument");
          return NULL;
        }
        PyTuple_SET_ITEM(args, (Py_ssize_t)(i-1), v);
      }
      r = PyObject_CallFunctionObjArgs(CompoundType, functor, args, NULL);
      Py_DECREF(functor);
      Py_DECREF(args);
      return r;
    }
    case PL_NIL:
      return PyList_New(0);
    case PL_LIST_PAIR:
    { PyObject *list = PyList_New(0);
      term_t head = PL_new_term_ref(), tail = PL_copy_term_ref(t);
      if ( !list )
        return NULL;
      while ( PL_get_list(tail, head, tail) )
      { PyObject *v = get_value(head);
        if ( !v || PyList_Append(list, v) < 0 )
        { Py_XDECREF(v);
          Py_DECREF(list);
          return NULL;
        }
        Py_DECREF(v);
      }
      if ( !PL_get_nil(tail) )          /* a partial list: keep its tail */
      { PyObject *rest = get_value(tail), *bar, *tup, *c;
        if ( !rest )
        { Py_DECREF(list);
          return NULL;
        }
        bar = PyUnicode_FromString("|");
        tup = PyTuple_Pack(1, rest);
        c = PyObject_CallFunctionObjArgs(CompoundType, bar, tup, NULL);
        Py_XDECREF(bar);
        Py_XDECREF(tup);
        Py_DECREF(rest);
        if ( !c || PyList_Append(list, c) < 0 )
        { Py_XDECREF(c);
          Py_DECREF(list);
          return NULL;
        }
        Py_DECREF(c);
      }
      return list;
    }
    case PL_STRING:
      return call1(StringType, text_of(t, CVT_STRING));
    case PL_VARIABLE:
      return call1(VarType, PyUnicode_FromString("_"));
    default:
      return call1(StringType, text_of(t, CVT_WRITEQ));
  }
  PyErr_SetString(PyExc_RuntimeError, "cannot read a Prolog term");
  return NULL;
}

/* ---- running a goal ----------------------------------------------------- */

static PyObject *
exception_tuple(term_t exc, module_t kbapi)
{ /* ("error", message, term_text): the message from kbapi:kb_message/2,
     computed while the exception term is still alive. */
  PyObject *text = text_of(exc, CVT_WRITEQ);
  PyObject *message = NULL, *r;
  predicate_t pred = PL_predicate("kb_message", 2, "kbapi");
  term_t a0 = PL_new_term_refs(2);

  if ( !text )
    return NULL;
  if ( PL_put_term(a0, exc) &&
       PL_call_predicate(kbapi, PL_Q_NODEBUG|PL_Q_CATCH_EXCEPTION, pred, a0) )
    message = text_of(a0+1, CVT_ATOM|CVT_STRING);
  if ( !message )
  { PyErr_Clear();
    message = text;
    Py_INCREF(message);
  }
  r = Py_BuildValue("(sNN)", "error", message, text);
  return r;
}

/* query(module, predicate, args, limit) -> list[dict] | ("error", msg, text) | None */
static PyObject *
fq_query(PyObject *self, PyObject *pyargs)
{ unsigned long long mod_h, pred_h;
  PyObject *goal_args, *vars = NULL, *answers = NULL, *result = NULL;
  long limit;
  fid_t fid;
  qid_t qid;
  term_t a0;
  Py_ssize_t n;

  if ( !PyArg_ParseTuple(pyargs, "KKO!l", &mod_h, &pred_h, &PyTuple_Type, &goal_args, &limit) )
    return NULL;
  n = PyTuple_GET_SIZE(goal_args);
  if ( !(fid = PL_open_foreign_frame()) )
    return PyErr_Format(PyExc_RuntimeError, "no Prolog engine on this thread");
  if ( !(vars = PyDict_New()) )
    goto out;
  a0 = PL_new_term_refs((int)n);
  for (Py_ssize_t i = 0; i < n; i++)
  { int rc = put_value(a0+(term_t)i, PyTuple_GET_ITEM(goal_args, i), vars);
    if ( rc == UNSUPPORTED )
    { result = Py_None;
      Py_INCREF(result);
      goto out;
    }
    if ( rc != 1 )
    { PyErr_SetString(PyExc_RuntimeError, "cannot build the goal's term");
      goto out;
    }
  }
  if ( !(answers = PyList_New(0)) )
    goto out;
  qid = PL_open_query((module_t)mod_h, PL_Q_NODEBUG|PL_Q_CATCH_EXCEPTION|PL_Q_EXT_STATUS,
                      (predicate_t)pred_h, a0);
  for (;;)
  { int status;
    PyObject *answer, *name, *ref;
    Py_ssize_t pos = 0;
    buf_mark_t mark;

    if ( limit >= 0 && PyList_GET_SIZE(answers) >= limit )
      break;
    status = PL_next_solution(qid);
    if ( status == PL_S_EXCEPTION )
    { result = exception_tuple(PL_exception(qid), (module_t)mod_h);
      PL_cut_query(qid);
      goto out;
    }
    if ( status == PL_S_FALSE )
      break;
    if ( !(answer = PyDict_New()) )
    { PL_cut_query(qid);
      goto out;
    }
    /* the texts read for one answer are released after it: a query with a
       million answers would otherwise stack a million of them ("Too many
       stacked strings", a fatal error) */
    PL_mark_string_buffers(&mark);
    while ( PyDict_Next(vars, &pos, &name, &ref) )
    { PyObject *v = get_value((term_t)PyLong_AsUnsignedLongLong(ref));
      if ( !v || PyDict_SetItem(answer, name, v) < 0 )
      { Py_XDECREF(v);
        Py_DECREF(answer);
        PL_release_string_buffers_from_mark(mark);
        PL_cut_query(qid);
        goto out;
      }
      Py_DECREF(v);
    }
    PL_release_string_buffers_from_mark(mark);
    if ( PyList_Append(answers, answer) < 0 )
    { Py_DECREF(answer);
      PL_cut_query(qid);
      goto out;
    }
    Py_DECREF(answer);
    if ( status == PL_S_LAST )
      break;
  }
  PL_cut_query(qid);
  result = answers;
  answers = NULL;

out:
  Py_XDECREF(vars);
  Py_XDECREF(answers);
  PL_discard_foreign_frame(fid);
  return result;
}

static PyObject *
fq_init(PyObject *self, PyObject *args)
{ PyObject *c, *v, *s;
  if ( !PyArg_ParseTuple(args, "OOO", &c, &v, &s) )
    return NULL;
  Py_XSETREF(CompoundType, Py_NewRef(c));
  Py_XSETREF(VarType, Py_NewRef(v));
  Py_XSETREF(StringType, Py_NewRef(s));
  Py_RETURN_NONE;
}

static PyObject *
fq_symbol(PyObject *self, PyObject *noargs)
{ /* the address of a libswipl function as this module sees it: kb/engine.py
     checks it is the one pyswip loaded (one engine, not two). */
  return PyLong_FromUnsignedLongLong((unsigned long long)(uintptr_t)&PL_new_term_ref);
}

static PyMethodDef methods[] = {
  {"query", fq_query, METH_VARARGS, "query(module, predicate, args, limit) -> answers"},
  {"init", fq_init, METH_VARARGS, "init(Compound, Var, String)"},
  {"symbol", fq_symbol, METH_NOARGS, "address of PL_new_term_ref"},
  {NULL, NULL, 0, NULL}
};

static struct PyModuleDef module = {
  PyModuleDef_HEAD_INIT, "_fastkb", "The C hot path of kb/engine.py.", -1, methods
};

PyMODINIT_FUNC
PyInit__fastkb(void)
{ if ( !(AtomCache = PyDict_New()) ||
       !(s_functor = PyUnicode_InternFromString("functor")) ||
       !(s_args = PyUnicode_InternFromString("args")) ||
       !(s_name = PyUnicode_InternFromString("name")) ||
       !(s_value = PyUnicode_InternFromString("value")) ||
       !(s_underscore = PyUnicode_InternFromString("_")) )
    return NULL;
  return PyModule_Create(&module);
}
