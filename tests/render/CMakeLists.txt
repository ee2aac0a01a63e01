# tests/render/: whole frames on the prep phantoms, across backends' methods.
leapcast_add_test(render_phantom_lossless_test
  SOURCES phantom_lossless_test.cpp
  LIBS leapcast_driver leapcast_software_internals leapcast_prep
  LABELS render)
