# demla::text — header-only helpers shared by every library (demla::la included, which must not
# depend on demla::dem): the number formatter (one way to print a double) and printf-style text.
demla_add_library(demla_text ALIAS demla::text)
