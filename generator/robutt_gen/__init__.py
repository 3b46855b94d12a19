"""robutt_gen - validate a Robutt knowledge base and compile it to C tables.

Stages (each in its own module):
  xmlio      parse safely, keep line numbers, validate against the XSD
  model      build the typed model from the validated trees
  checks     semantic checks (all errors gathered, then exit 2)
  compile    lower the model to fixed-point tables
  render     pure jinja2 rendering (StrictUndefined)
  writer     atomic write of the output files
  reference  floating-point reference evaluator (the test oracle)
"""

FORMAT_VERSION = 4  # must match RB_KB_FORMAT_VERSION in firmware/include/rb_kb_format.h
