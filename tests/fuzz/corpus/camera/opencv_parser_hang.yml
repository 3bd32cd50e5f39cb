%YAML 1.0
 -p
p
-