# Tests of demla::dem: one file per source file of dem/src.
