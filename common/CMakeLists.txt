# demla::text — header-only helpers shared by every library (demla::la included, which must not
# depend on demla::dem): the number formatter (one way to print a double), printf-style text and markup escaping.
demla_add_library(demla_text ALIAS demla::text)
