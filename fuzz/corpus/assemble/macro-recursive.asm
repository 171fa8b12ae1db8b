m macro x
 m x
 endm
 m 1
