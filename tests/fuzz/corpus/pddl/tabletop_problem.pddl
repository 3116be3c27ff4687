; a problem of the shipped affordance domain, as `affctx plan` writes them
(define (problem scoop-beans) (:domain affordance)
  (:objects spoon trowel bowl - item beans - prop)
  (:init (hand-empty) (on-table spoon) (on-table trowel) (on-table bowl) (empty spoon) (empty trowel) (empty bowl)
         (has-grasp spoon) (has-scoop spoon) (is-spoon spoon) (has-grasp trowel) (has-scoop trowel)
         (has-contain bowl) (is-bowl bowl) (is-beans beans))
  (:goal (and (scooped beans spoon) (exists (?c - item) (in trowel ?c)))))
